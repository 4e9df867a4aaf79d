"""The steering lock as a constraint of the route duty cycle's IPOPT: on a route whose free optimum turns
front2's inner wheel past its lock, the optimum sits on the lock, where the steady state's balance
(written out here) says, and no design of a brute-force scan that keeps the lock wears less."""
from __future__ import annotations

import contextlib
import io
import json
import math
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
import yaml
from scipy.optimize import brentq

from optim.routes import _duty as duty
from optim.routes import _lock as route_lock
from tests.models.test_route_newton import balance_fsolve
from tests.optim.studies import route_duty_problem

LOCK2 = 15.0  # deg: front2's lock, below what its inner wheel needs at the free optimum (about 18 deg)
TIGHT = (1 / 14.0, 10 / 3.6)  # the route's tight station: curvature [1/m], speed [m/s]


def study_data(kinematics):
    return {"study": "route_lock", "vehicle": {
                "preset": "heavy_passenger_vehicle", "kinematics": kinematics,
                "axle_overrides": {"front1": {"max_steer_deg": 60.0}, "front2": {"max_steer_deg": LOCK2, "steer": 0.3}}},
            "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [60.0]},
            "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
            "objective": {"measure": "total"},
            "route": {"routes": [{"name": "a", "segments": [{"length": 30.0, "radius": 14.0, "speed_kmh": 10.0},
                                                             {"length": 200.0, "radius": -150.0, "speed_kmh": 50.0}]}],
                      "profile": {"lateral_acceleration": 3.0}}}


def problem(tmp_path, kinematics):
    study, _, _, _, prob = route_duty_problem(tmp_path, study_data(kinematics), "total", (0, 1, 2, 3))
    return study, prob


def front2_angle(vehicle, s2, kinematics):
    """front2's road-wheel angle [rad] at the tight station with gain s2 (parallel steering: s2 |delta_ref|),
    delta_ref from the balance written here: the linear small-angle equations solved by numpy, or the
    exact single track's vector balance solved by fsolve (tests/models/test_route_newton.py)."""
    axles = list(vehicle.axles)
    axles[1] = replace(axles[1], steer=s2)
    v = replace(vehicle, axles=tuple(axles))
    kappa, speed = TIGHT
    if kinematics == "small_angle":
        # alpha_i = beta + x_i kappa - s_i delta; sum C alpha = -M V^2 kappa, sum x C alpha = 0
        x, C, s = (np.array([getattr(a, k) for a in v.axles]) for k in ("x", "cornering_stiffness", "steer"))
        A = np.array([[C.sum(), -(C * s).sum()], [(x * C).sum(), -(x * C * s).sum()]])
        b = np.array([-v.mass * speed**2 * kappa - (C * x).sum() * kappa, -(x * x * C).sum() * kappa])
        delta = np.linalg.solve(A, b)[1]
    else:
        delta = balance_fsolve(v, kappa, speed, [0.0, 0.4, 0.0])[1]
    return s2 * abs(delta)


@pytest.mark.parametrize("kinematics", ["small_angle", "exact"])
def test_the_duty_optimum_sits_on_the_lock_and_beats_every_drivable_design_of_a_scan(tmp_path, kinematics):
    study, prob = problem(tmp_path, kinematics)
    lock = math.radians(LOCK2)
    res = duty.solve(prob)
    assert res["success"] and res["lock_stations"] == 1  # the 150 m bend cannot come near the lock
    # the design at which front2's inner wheel reaches its lock at the tight station, by the balance above
    s_lock = brentq(lambda s: front2_angle(study.vehicle, s, kinematics) - lock, 0.3, 1.0, xtol=1e-13)
    assert res["x"][0] == pytest.approx(s_lock, abs=1e-6)
    assert front2_angle(study.vehicle, res["x"][0], kinematics) == pytest.approx(lock, abs=1e-6)
    # brute force: the objective on a grid, drivable where the balance keeps front2 within its lock
    grid = np.linspace(0.3, 1.0, 141)
    values = np.array(prob.functions()[0].map(grid.size)(grid[None, :])).ravel()
    drivable = np.array([front2_angle(study.vehicle, s, kinematics) <= lock for s in grid])
    assert not drivable[np.argmin(values)]  # the free optimum breaks the lock
    best = int(np.argmin(np.where(drivable, values, np.inf)))
    assert res["objective"] <= values[best] * (1 + 1e-9)
    assert abs(res["x"][0] - grid[best]) <= grid[1] - grid[0]


@pytest.mark.parametrize("kinematics, derivatives", [("small_angle", "gradient"), ("exact", "gradient"),
                                                     ("exact", "hessian")])
def test_the_lock_constraint_derivatives_match_finite_differences(tmp_path, monkeypatch, kinematics, derivatives):
    """Exact gradients; and exact Hessians where the problem has them: the small-angle closed form, and the
    Newton-solved stations' two polishing steps (``derivatives: gradient`` takes one step through the held
    Jacobian, for IPOPT's limited-memory Hessian, as the route totals do)."""
    from optim.routes import _newton as newton

    monkeypatch.setattr(newton, "DERIVATIVES", derivatives)
    _, prob = problem(tmp_path, kinematics)
    assert prob.hessian == ("exact" if kinematics == "small_angle" else newton.HESSIAN[derivatives])
    (expr, lo, hi, label), = [c for c in prob.constraints if c[3].startswith("steering_lock[front2]")]
    assert hi == pytest.approx(math.radians(LOCK2), abs=1e-7) and lo == -hi and label.endswith("on a, as_specified")
    f = ca.Function("g", [prob.d], [expr])
    grad = ca.Function("dg", [prob.d], [ca.jacobian(expr, prob.d)])
    hess = ca.Function("hg", [prob.d], [ca.hessian(expr, prob.d)[0]])
    h = 1e-5
    for x in (0.35, 0.6, 0.9):
        fd = (float(f(x + h)) - float(f(x - h))) / (2 * h)
        fd2 = (float(f(x + h)) - 2 * float(f(x)) + float(f(x - h))) / h**2
        assert float(grad(x)) == pytest.approx(fd, rel=1e-7)
        if prob.hessian == "exact":
            assert float(hess(x)) == pytest.approx(fd2, rel=1e-3, abs=1e-6)


def test_a_station_the_screening_misses_joins_the_constraints_at_the_optimum(tmp_path, monkeypatch):
    """With no station screened in, IPOPT's first optimum breaks the lock at the tight station; it joins the
    constraints and the second solve ends where the screened problem does."""
    _, screened = problem(tmp_path, "small_angle")
    expected = duty.solve(screened)
    monkeypatch.setattr(route_lock, "SCREEN", 10.0)
    _, prob = problem(tmp_path, "small_angle")
    assert prob.lock_stations() == 0
    res = duty.solve(prob)
    assert res["lock_rounds"] == 1 and res["lock_stations"] == 1
    assert res["x"][0] == pytest.approx(expected["x"][0], abs=1e-7)


def test_the_route_report_says_the_duty_optimum_is_drivable_and_what_the_circles_optimum_was_held_to(tmp_path):
    """The duty optimum holds the lock at every station; the circle's optimum only on its circle, and the report
    says whether, checked at the route's stations, it can drive them (by the balance above)."""
    from optim.cli import run_main
    from optim.pipeline import load_study

    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(study_data("small_angle"), sort_keys=False))
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert run_main([str(path), "--out", str(tmp_path / "out"), "--no-figures"]) == 0
    out = tmp_path / "out"
    results = json.loads((out / "results.json").read_text())
    duty_cycle = results["route_duty_cycle"]
    assert duty_cycle["steering_lock"]["duty_optimum"] == []
    assert duty_cycle["solver"]["lock_stations"] == 1
    report = (out / "report.md").read_text()
    assert "Not drivable - duty_optimum" not in report
    assert "duty_optimum and tread_life_optimum need no more than the lock anywhere" in report
    x_c = results["route_duty_cycle"]["designs"]["circle_optimum"]["steer[front2]"]
    beyond = front2_angle(load_study(path).vehicle, x_c, "small_angle") > math.radians(LOCK2)
    assert beyond == bool(duty_cycle["steering_lock"]["circle_optimum"])
    held = "It is held to the steering lock on its own circle only"
    found = ("it needs more than a lock (**Not drivable - circle_optimum** above)" if beyond
             else "it needs no more than the lock anywhere")
    assert f"{held} (the core problem's constraint); checked at every curved station of these routes and load cases, {found}" in report
    assert ("**Not drivable - circle_optimum**" in report) == beyond
    f = results["route_duty_cycle"]["objective"]
    more = 100 * (f["circle_optimum"] / f["duty_optimum"] - 1)
    assert (f"The circle's optimum costs {more:.2f} % more" if more >= 0 else f"The circle's optimum wears {-more:.2f} % less") in report


def test_widening_and_the_refusal_take_the_traction_where_the_route_puts_it():
    """On the exact kinematics the traction holding a turn acts through the wheel angles: the steer a station
    needs depends on which axles drive, and the lock's check uses the route's drive split."""
    from models.presets import heavy_passenger_vehicle
    from optim.core._steering_lock import route_drive, station_steer
    from optim.routes._spec import LongitudinalSpec

    v = replace(heavy_passenger_vehicle(), kinematics="exact")
    rear = route_drive(v)
    assert rear.tolist() == [0.0, 0.0, 0.5, 0.5]
    front = route_drive(v, LongitudinalSpec(drive_split=[0.5, 0.5, 0.0, 0.0]))
    kappa, speed = np.array([1 / 12.0]), np.array([2.0])
    by_rear, by_front = (station_steer(v, kappa, speed, d)[0] for d in (rear, front))
    assert by_rear == pytest.approx(balance_fsolve(v, kappa[0], speed[0], [0.0, 0.5, 0.0])[1], rel=1e-9)
    assert abs(by_front - by_rear) > 1e-4


def exact_steer_on_crossfall(vehicle, kappa: float, speed: float, crossfall: float) -> float:
    """delta_ref of the exact single track (linear tyres, no load transfer) on a road that falls to the right by
    ``crossfall`` (tan phi), from the balance in the road plane written here: each axle's force along its
    wheel (traction T on the driven axles) and across it, turned into body axes; gravity's share across the
    road M g sin(phi) pulls to the right (-y of the road), the centripetal acceleration's share in the road
    plane is V^2 kappa cos(phi), both normal to the path (-sin beta, cos beta); and the yaw moment."""
    from scipy.optimize import fsolve

    from models.axles import default_drive_split
    from models.vehicle import GRAVITY

    phi = math.atan(crossfall)
    drive = np.array(default_drive_split(vehicle), float)
    omega = speed * kappa

    def residual(z):
        beta, delta, T = z
        total, moment = np.zeros(2), 0.0
        for a, share in zip(vehicle.axles, drive):
            w = speed * np.array([math.cos(beta), math.sin(beta)]) + omega * np.array([0.0, a.x])
            angle = a.steer * delta
            alpha = math.atan2(w[1], w[0]) - angle
            rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
            f = rot @ np.array([share * T, -a.cornering_stiffness * alpha])
            total += f
            moment += a.x * f[1]
        normal = np.array([-math.sin(beta), math.cos(beta)])
        gravity = -vehicle.mass * GRAVITY * math.sin(phi) * normal
        accel = speed**2 * kappa * math.cos(phi) * normal
        return [*(total + gravity - vehicle.mass * accel) / (vehicle.mass * GRAVITY), moment / (vehicle.mass * GRAVITY)]

    z, _, _, msg = fsolve(residual, [0.0, 0.3, 0.0], xtol=1e-14, full_output=True)
    assert max(abs(np.array(residual(z)))) < 1e-11, msg
    return float(z[1])


CROSSFALL = 0.08  # the tight station's: falling to the right, out of its left-hand turn (adverse)


@pytest.mark.parametrize("crossfall", [CROSSFALL, -CROSSFALL])
def test_the_lock_at_a_station_turns_the_wheels_as_its_crossfall_does(tmp_path, crossfall):
    """The lock's constraint at a station on a crossfall is front2's inner angle at the station's own steady
    state: the balance above with gravity's share across the road, not the flat road's."""
    data = study_data("exact")
    data["route"]["routes"][0]["segments"][0]["crossfall"] = crossfall
    study, _, _, _, prob = route_duty_problem(tmp_path, data, "total", (0, 1, 2, 3))
    (expr, _, _, _), = [c for c in prob.constraints if c[3].startswith("steering_lock[front2]")]
    angle = ca.Function("g", [prob.d], [expr])
    vehicle = replace(study.vehicle, cg_height=0.0, load_transfer=None)
    axles = list(vehicle.axles)
    for s2 in (0.4, 0.8):
        axles[1] = replace(axles[1], steer=s2)
        v = replace(vehicle, axles=tuple(axles))
        on_crossfall = s2 * abs(exact_steer_on_crossfall(v, *TIGHT, crossfall))
        flat = s2 * abs(exact_steer_on_crossfall(v, *TIGHT, 0.0))
        assert float(angle(s2)) == pytest.approx(on_crossfall, rel=1e-9)
        assert abs(on_crossfall - flat) > 1e-3 * flat  # the crossfall matters at this station
        assert (on_crossfall > flat) == (crossfall > 0)  # adverse crossfall: more steer


def test_widening_on_a_crossfall_ends_at_the_lock_of_the_stations_own_steady_state():
    """A corner on a crossfall sharper than the lock allows is widened to the curvature at which the balance
    above (crossfall included, both ways round the turn) turns the inner wheel exactly to its lock."""
    from models.presets import heavy_passenger_vehicle
    from optim.core._steering_lock import widen
    from optim.routes import Route

    v = replace(heavy_passenger_vehicle(), kinematics="exact", cg_height=0.0, load_transfer=None)
    kappa = np.array([1 / 6.0, -1 / 6.0, 1 / 6.0])
    cross = np.array([CROSSFALL, CROSSFALL, -CROSSFALL])
    speed, ds = np.full(3, 4.0), np.full(3, 1.0)
    route = Route("r", 1.0, "csv", np.cumsum(ds) - 0.5, ds, kappa, speed, np.zeros(3), crossfall=cross)
    widened, summary = widen(route, [v])
    assert summary["stations"] == 3
    i, lock = max(((i, math.radians(a.max_steer_deg) / a.steer) for i, a in enumerate(v.axles) if a.max_steer_deg),
                  key=lambda t: -t[1])
    for k in range(3):
        need = abs(exact_steer_on_crossfall(v, widened.curvature[k], speed[k], cross[k]))
        assert need == pytest.approx(lock, rel=1e-8), (k, i)
    # a right-hand turn on a road falling to the right is banked into the turn: it drives tighter
    assert abs(widened.curvature[1]) > abs(widened.curvature[0])
