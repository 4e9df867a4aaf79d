"""Crossfall and grade in route input (segments, CSV) and through the route stage."""
import math

import casadi as ca
import numpy as np
import pytest

from models.presets import light_commercial_vehicle
from models.route import param_args, stations_function
from models.vehicle import GRAVITY

VEH = light_commercial_vehicle()


def station(curvature, speed):
    f = stations_function(2, 1)
    args = param_args(VEH.params(), ca.DM([1e5, 1e5]), ca.DM([0.0, 1.0]), ca.DM([0.6, 0.4]), 0.0)
    return {k: np.array(v).ravel() for k, v in zip(f.name_out(), f(*args, curvature, speed, 0.0, 0.0, 0.0))}


def test_crossfall_beyond_its_range_is_refused(tmp_path):
    import yaml

    from optim import StudyError
    from optim.pipeline import load_study

    data = {"study": "x", "vehicle": {"preset": "light_commercial_vehicle"},
            "maneuver": {"kind": "fixed_path", "radius": 100.0, "speeds_kmh": [30]},
            "route": {"routes": [{"name": "r", "segments": [{"length": 100, "straight": True, "speed_kmh": 50, "crossfall": 0.2}]}]}}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(StudyError) as exc:
        load_study(path)
    assert any("route.routes[0].segments[0].crossfall" in m and "0.15" in m for m in exc.value.messages), exc.value.messages


def test_csv_crossfall_beyond_its_range_is_refused(tmp_path):
    from optim.routes import RouteError
    from optim.routes import _csv_file as csv_file
    from optim.routes._spec import CsvSpec, ProfileSpec

    x = np.linspace(0, 200, 21)
    rows = ["x,y,crossfall"] + [f"{xi},{0.001 * xi**2},{0.3 if i == 7 else 0.02}" for i, xi in enumerate(x)]
    (tmp_path / "r.csv").write_text("\n".join(rows) + "\n")
    with pytest.raises(RouteError) as exc:
        csv_file.load(CsvSpec(file="r.csv"), 2.0, ProfileSpec(), tmp_path)
    assert "row 9" in exc.value.message and "crossfall" in exc.value.message


def test_route_stage_counts_the_crossfall_of_a_straight(tmp_path):
    """A 1 km straight with 2.5 % crossfall: each axle's lateral work F_i^2 / C_i over 1000 m, F as on a station."""
    import json

    from optim.pipeline import run

    data = {"study": "x", "vehicle": {"preset": "light_commercial_vehicle"},
            "maneuver": {"kind": "fixed_path", "radius": 100.0, "speeds_kmh": [30]},
            "route": {"routes": [{"name": "r", "step": 10.0, "segments": [
                {"length": 1000, "straight": True, "speed_kmh": 60, "crossfall": 0.025},
                {"length": 100, "radius": 200, "speed_kmh": 40}]}],
                "optimise": False, "global_check": 0, "compare_circle": False}}
    out = run(data, out=tmp_path / "run", figures=False)
    entry = json.loads(out.results_json.read_text())["route"][0]
    a, b = VEH.axles[0].x, -VEH.axles[1].x
    total = VEH.mass * GRAVITY * math.sin(math.atan(0.025))
    F = np.array([total * b / (a + b), total * a / (a + b)])
    C = np.array([ax.cornering_stiffness for ax in VEH.axles])
    curve = station(1 / 200, 40 / 3.6)["lateral_work"] * 100.0
    got = np.array([ax["lateral_friction_work"] for ax in entry["axles"]])
    np.testing.assert_allclose(got, F**2 / C * 1000.0 + curve, rtol=1e-9)


def test_duty_cycle_under_friction_work_sums_lateral_and_longitudinal_work(tmp_path):
    """The route stage's duty objective under a physical measure: friction work per metre, not load-weighted."""
    import json

    from optim.pipeline import run

    data = {"study": "x", "vehicle": {"preset": "light_commercial_vehicle"},
            "maneuver": {"kind": "fixed_path", "radius": 100.0, "speeds_kmh": [30]},
            "design": {"variables": [{"name": "steer", "axle": "rear", "bounds": [-0.2, 0.2]}]},
            "objective": {"measure": "friction_work"},
            "route": {"routes": [{"name": "r", "step": 10.0, "segments": [
                {"length": 500, "straight": True, "speed_kmh": 60, "crossfall": 0.02},
                {"length": 200, "radius": 150, "speed_kmh": 40}]}], "global_check": 0, "compare_circle": False}}
    out = run(data, out=tmp_path / "run", figures=False)
    res = json.loads(out.results_json.read_text())
    duty = res["route_duty_cycle"]
    entry = res["route"][0]
    assert duty["measure"] == "friction_work"
    work = sum(a["friction_work"] for a in entry["axles"]) / entry["distance"]
    assert duty["objective"]["duty_optimum"] == pytest.approx(work, rel=1e-9)
    assert duty["objective"]["duty_optimum"] <= duty["objective"]["baseline"] * (1 + 1e-9)
    # on two axles the force and moment balance fix both slip angles whatever the axles steer: the convex bound
    # (steering free at every station, the longitudinal work a constant) is the fixed linkage's friction work
    assert duty["bound"]["basis"]["applies"] is True
    assert duty["bound"]["fun"] == pytest.approx(work, rel=1e-6)


@pytest.mark.parametrize("crossfall, lifts", [(0.0, False), (0.08, True), (-0.08, False)])
def test_a_crossfall_falling_out_of_the_bend_lifts_the_inner_wheel_sooner(crossfall, lifts):
    """Rigid body: the inner wheels lift at the side acceleration g T / (2 h) in the road plane (by hand, 5.93 m/s^2
    for h = 1.2 m, T = 1.45 m); a bend at 5.5 m/s^2 holds flat and banked into the turn, not with the road
    falling out of it, where gravity's share adds g sin(phi)."""
    from dataclasses import replace
    from types import SimpleNamespace

    from optim.routes import Route
    from optim.routes._checks import hold_check

    vehicle = replace(VEH, cg_height=1.2)
    assert GRAVITY * 1.45 / 2.4 == pytest.approx(5.927, abs=1e-3)
    kappa = 1 / 50.0
    v = math.sqrt(5.5 / kappa)
    one = np.ones(1)
    route = Route("r", 1.0, "segments", s=0.5 * one, ds=one, curvature=kappa * one, speed=v * one,
                  acceleration=0 * one, crossfall=crossfall * one)
    errors = hold_check(route, 0, SimpleNamespace(name="full", vehicle=vehicle), friction_limit=2.0)
    assert bool(errors) is lifts
    if lifts:
        assert "lifts an inner wheel" in errors[0][1] and "6.26 m/s^2 in the road plane" in errors[0][1]
