"""Steering lock: refusals (circle and route, end to end), the tightest-path widening of data routes, bad input."""
import contextlib
import io
import math
import types
from pathlib import Path

import numpy as np
import pytest

from models.handling import equivalent_wheelbase, understeer_gradient
from optim import StudyError
from optim.core._steering_lock import drivable
from optim.pipeline import load_study
from optim.routes import _loadcases as loadcases
from optim.routes import build
from optim.routes._spec import RouteBlockSpec
from tests.optim.studies import write_study

ROOT = Path(__file__).resolve().parents[3]
LOCK = 35.0
VAN = {"mass": 3000.0, "yaw_inertia": 5000.0, "axles": [
    {"name": "front", "x": 1.5, "cornering_stiffness": 1.2e5, "steer": 1.0, "max_steer_deg": LOCK},
    {"name": "rear", "x": -2.0, "cornering_stiffness": 1.4e5}]}


def run_cli(study: Path, out: Path):
    """``python -m optim.run STUDY --out OUT --no-figures`` in this process: its exit code and what it prints."""
    from optim.cli import run_main

    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = run_main([str(study), "--out", str(out), "--no-figures"])
    return types.SimpleNamespace(returncode=code, stdout=stdout.getvalue(), stderr=stderr.getvalue())


def circle(radius, speeds, vehicle=None):
    return {"study": "lock", "vehicle": vehicle or {"preset": "truck_8x4_laden"},
            "maneuver": {"kind": "fixed_path", "radius": radius, "speeds_kmh": speeds}}


def test_a_circle_needing_more_than_the_lock_is_refused_end_to_end(tmp_path):
    """9.2 m at 5 km/h: above the exact turning circle, but the (small-angle) steady state needs more than 39 deg."""
    # small-angle pinned: the hand calculation is the linear small-angle model (the preset's default, exact
    # kinematics, needs 37.8 deg here, within the lock)
    vehicle = {"preset": "truck_8x4_laden", "kinematics": "small_angle"}
    res = run_cli(write_study(tmp_path, circle(9.2, [5.0], vehicle)), tmp_path / "out")
    assert res.returncode == 2 and not (tmp_path / "out").exists()
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "maneuver.speeds_kmh[0]" in lines[0] and "5 km/h on the 9.2 m circle" in lines[0]
    # the angle it needs, by hand: delta = (L_eq + K V^2) / R of the linear model (Winkler's closed form)
    from models.presets import truck_8x4_laden

    p = truck_8x4_laden().params()
    v = 5 / 3.6
    need = math.degrees((float(equivalent_wheelbase(p)) + float(understeer_gradient(p)) * v**2) / 9.2)
    assert f"axle 'front1' needs {need:.1f} deg, beyond its 39 deg lock" in lines[0]
    assert f"{need:.1f}" == "40.7"  # the example of docs/vehicle-geometry.md


def test_a_circle_below_the_turning_circle_is_refused(tmp_path):
    with pytest.raises(StudyError, match=r"maneuver.radius: 8 m is below the vehicle's turning circle: .* 8\.86 m"):
        load_study(write_study(tmp_path, circle(8.0, [5.0])))


def test_a_circle_within_the_lock_loads(tmp_path):
    assert load_study(write_study(tmp_path, circle(12.0, [5.0, 10.0]))).maneuver.radius == 12.0


@pytest.mark.parametrize("lock", [0.0, 89.5, 120.0])
def test_a_lock_of_zero_or_past_89_deg_is_bad_input(tmp_path, lock):
    data = circle(200.0, [20.0], {"preset": "truck_8x4_laden", "axle_overrides": {"front1": {"max_steer_deg": lock}}})
    res = run_cli(write_study(tmp_path, data), tmp_path / "out")
    assert res.returncode == 2 and not (tmp_path / "out").exists()
    line, = res.stderr.strip().splitlines()
    assert "vehicle.axle_overrides.front1.max_steer_deg" in line and "outside the physical range (0, 89] deg" in line


def test_a_body_shorter_than_its_axle_spread_is_bad_input(tmp_path):
    data = circle(200.0, [20.0], {"preset": "truck_8x4_laden", "body": {"length": 6.5, "width": 2.55, "front_overhang": 1.0}})
    res = run_cli(write_study(tmp_path, data), tmp_path / "out")
    assert res.returncode == 2 and not (tmp_path / "out").exists()
    line, = res.stderr.strip().splitlines()
    assert "vehicle.body.length" in line and "shorter than its front overhang 1 m plus the axle spread 7 m" in line


# ---------------------------------------------------------------- routes
def corner_csv(tmp_path, radius=4.0, speed_kmh=5.0, straight_length=40.0) -> str:
    """A straight, a 90 deg arc of ``radius``, a straight (40 m each by default); points 0.5 m apart, a constant speed."""
    h = 0.5
    straight = np.arange(-straight_length, 0.0, h)
    phi = np.arange(0.0, math.pi / 2, h / radius)
    x = np.concatenate([straight, radius * np.sin(phi), np.full(len(straight), radius)])
    y = np.concatenate([np.zeros(len(straight)), radius * (1 - np.cos(phi)), radius - straight[::-1]])  # away from the arc
    rows = "\n".join(f"{a:.6f},{b:.6f},{speed_kmh}" for a, b in zip(x, y))
    (tmp_path / "corner.csv").write_text("x,y,speed_kmh\n" + rows + "\n")
    return "corner.csv"


def route_study(tmp_path, straight_length=40.0, **block):
    csv = corner_csv(tmp_path, straight_length=straight_length)
    return {**circle(200.0, [20.0], dict(VAN)), "route": {
        "routes": [{"name": "corner", "step": 0.5, "csv": {"file": csv, "smoothing_window": 2.0}}],
        "optimise": False, "global_check": 0, **block}}


def test_a_route_station_beyond_the_lock_is_refused_end_to_end(tmp_path):
    res = run_cli(write_study(tmp_path, route_study(tmp_path)), tmp_path / "out")
    assert res.returncode == 2 and not (tmp_path / "out").exists()
    line, = res.stderr.strip().splitlines()
    assert "route.routes[0]: load case as_specified: station " in line
    assert " radius " in line and "5.0 km/h: the inner road wheel of axle 'front' needs" in line
    assert f"beyond its {LOCK:g} deg lock; give route.min_radius: vehicle" in line
    station = int(line.split("station ")[1].split()[0])
    at = float(line.split(" at ")[1].split(" m,")[0])
    assert 40.0 < at < 40.0 + 2 * math.pi  # in the corner
    assert station == pytest.approx(at / 0.5, abs=1)


def test_min_radius_vehicle_widens_to_the_hand_calculated_tightest_radius(tmp_path):
    """The van's small-angle steady state needs delta = kappa (L + K V^2): at the lock kappa_max =
    lock / (L + K V^2). Every station sharper than that gets kappa_max and keeps its heading change."""
    study = load_study(write_study(tmp_path, route_study(tmp_path, min_radius="vehicle")))
    block = RouteBlockSpec.model_validate(study.spec["route"])
    before = build(block.routes[0], block.profile, tmp_path)
    cases, _ = loadcases.resolve(block, study.vehicle)
    after, = drivable((before,), block, [c.vehicle for c in cases])
    L, a, b, m, cf, cr = 3.5, 1.5, 2.0, 3000.0, 1.2e5, 1.4e5
    K = m / L * (b / cf - a / cr)
    v = 5.0 / 3.6
    k_max = math.radians(LOCK) / (L + K * v**2)
    sharp = np.abs(before.curvature) > k_max
    assert sharp.sum() > 5
    np.testing.assert_allclose(before.speed[sharp], v, rtol=1e-12)  # the corner as drawn: no speed capped by the profile
    tol = 1e-8  # the lock check's own tolerance, 1e-9 rad on a 0.61 rad lock, and the bisection's
    np.testing.assert_allclose(np.abs(after.curvature[sharp]), k_max, rtol=tol)
    np.testing.assert_array_equal(after.curvature[~sharp], before.curvature[~sharp])
    np.testing.assert_allclose(after.curvature * after.ds, before.curvature * before.ds, rtol=1e-12)  # heading kept
    np.testing.assert_allclose(after.ds[sharp], before.ds[sharp] * np.abs(before.curvature[sharp]) / k_max, rtol=tol)
    w = after.info["min_radius"]
    assert w["stations"] == sharp.sum()
    assert w["distance_after"] - w["distance_before"] == pytest.approx(after.distance - before.distance, rel=1e-12)
    assert w["share_of_distance"] == pytest.approx(after.ds[sharp].sum() / after.distance, rel=1e-12)
    assert w["largest_radius_change"] == pytest.approx(1 / k_max - 1 / np.abs(before.curvature).max(), rel=tol)
    assert w["smallest_radius_after"] == pytest.approx(1 / k_max, rel=tol)


def test_min_radius_vehicle_route_runs_and_reports_the_widening(tmp_path):
    res = run_cli(write_study(tmp_path, route_study(tmp_path, min_radius="vehicle")), tmp_path / "out")
    assert res.returncode == 0, res.stderr
    report = (tmp_path / "out" / "report.md").read_text()
    assert "**corner** follows the tightest path the vehicle can drive (`route.min_radius: vehicle`)" in report
    assert "% of the route's distance), radii widened by up to" in report


def test_a_route_design_that_needs_more_than_the_lock_is_flagged(tmp_path):
    """The van with a counter-steered rear axle (gain -0.2, 10 deg lock): at the study's gains the widened
    corner is drivable; a design counter-steering twice as hard needs about 14 deg at the rear and is
    reported as not drivable, naming the axle."""
    from optim.routes._evaluate import lock_refusals as _lock_refusals

    van = {**VAN, "axles": [VAN["axles"][0], {**VAN["axles"][1], "steer": -0.2, "max_steer_deg": 10.0}]}
    data = {**route_study(tmp_path, straight_length=8.0, min_radius="vehicle"), "vehicle": van,
            "design": {"variables": [{"name": "steer", "axle": "rear", "bounds": [-0.5, 0.0]}]}}
    block = RouteBlockSpec.model_validate(data.pop("route"))  # the route built once, here
    study = load_study(data)
    cases, _ = loadcases.resolve(block, study.vehicle)
    routes = drivable((build(block.routes[0], block.profile, tmp_path),), block, [c.vehicle for c in cases])
    assert _lock_refusals(study, routes, cases, [-0.2]) == []
    message, = _lock_refusals(study, routes, cases, [-0.4])
    need = float(message.split("needs ")[1].split(" deg")[0])
    assert "the inner road wheel of axle 'rear'" in message and need > 10.0
    # the route already follows the study vehicle's tightest path: no advice to widen it
    assert message.endswith("the route follows the tightest path of the study's vehicle, which this design steers past")


@pytest.mark.parametrize("kinematics", ["exact", "small_angle"])
def test_an_optimum_that_would_need_more_than_the_lock_sits_on_it(kinematics):
    """On an 11 m circle the wear-optimal gain of front2 (its kinematic gain, near 0.69) needs more than a
    22 deg lock: IPOPT's optimum is the scan's best drivable gain, where front2's wheel is at its lock."""
    import casadi as ca

    from models.steady_state import vehicle_outputs
    from optim.pipeline import solve
    from optim.problem import build_problem

    lock, speeds = 22.0, [5.0, 10.0]
    data = {**circle(11.0, speeds, {"preset": "truck_8x4_laden", "kinematics": kinematics,
                                    "axle_overrides": {"front2": {"steer": 0.5, "max_steer_deg": lock}}}),
            "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
            "objective": {"measure": "max_axle"}}
    study = load_study(data)
    res = solve(study)
    assert res.optimum.solver.status == "Solve_Succeeded"
    s2 = res.optimum.design["steer[front2]"]
    prob = build_problem(study)
    f = ca.Function("f", [prob.d], [prob.outputs["objective"], prob.outputs["steer"]])
    gains = np.linspace(0.3, 1.0, 351)
    wear, steer = zip(*(f(g) for g in gains))
    wear = np.array([float(w) for w in wear])
    need = np.degrees(gains * np.array([np.max(np.abs(np.array(s))) for s in steer]))  # front2's wheel angle
    assert need[np.argmin(wear)] > lock  # unconstrained, the optimum is not drivable
    best = np.argmin(np.where(need <= lock, wear, np.inf))
    assert abs(s2 - gains[best]) <= gains[1] - gains[0]
    assert res.optimum.objective <= wear[best] * (1 + 1e-9)
    at_optimum = vehicle_outputs(res.optimum.vehicle, "fixed_path", 11.0, [v / 3.6 for v in speeds])["steer"]
    assert math.degrees(s2 * np.max(np.abs(at_optimum))) == pytest.approx(lock, abs=1e-6)  # on the lock
