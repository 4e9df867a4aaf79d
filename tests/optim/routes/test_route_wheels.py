"""Per wheel on the two-track model: each axle's outer and inner wheels' friction work along a route, against a
hand calculation on a circle from the station's steady state, and summing to the axle's totals."""
import json
import math

import numpy as np
import pytest
import yaml

from models.kinematics import LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD
from optim.routes._stations import Stations, station_values, wheel_work
from tests.optim.studies import route_duty_problem

RADIUS, SPEED_KMH, LENGTH = 20.0, 15.0, 60.0


def study_data(sign=1.0):
    return {"study": "wheels", "vehicle": {"preset": "heavy_passenger_vehicle", "kinematics": "exact", "model": "two_track"},
            "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [60.0]},
            "objective": {"measure": "total"},
            "route": {"routes": [{"name": "circle", "segments": [
                {"length": LENGTH, "radius": sign * RADIUS, "speed_kmh": SPEED_KMH}]}], "optimise": False}}


def setup(tmp_path, sign):
    return route_duty_problem(tmp_path, study_data(sign), "total", (0, 1, 2, 3))


def by_hand(vehicle, beta, delta, kappa):
    """Per axle {outer, inner}: (lateral work, twin scrub work) per metre, wheel by wheel.

    Slip angle alpha = atan2(sin(beta) + x kappa, cos(beta) - y kappa) - s delta (parallel steering), each tyre
    C/n alpha^2 (linear tyres: the axle's stiffness shared by its n tyres). A twin's two tyres (at the hub's
    y +- spacing/2, both at a quarter of the axle's load: no load transfer) roll at the ground speeds
    u = cos(beta) - y kappa (unsteered); the hub turns at the speed where their forces C_x (u_h - u)/u cancel,
    the harmonic mean for equal loads, and each does C_x sigma^2 u."""
    out = []
    left_inner = kappa > 0
    for a in vehicle.axles:
        sides = {}
        for sign in (1.0, -1.0):
            hub = sign * a.track_width / 2
            ys = [hub - sign * a.twin_spacing / 2, hub + sign * a.twin_spacing / 2] if a.tyres == 4 else [hub]  # a single tyre on each side
            alphas = [math.atan2(math.sin(beta) + a.x * kappa, math.cos(beta) - y * kappa) - a.steer * delta for y in ys]
            lateral = sum(a.cornering_stiffness / a.tyres * al**2 for al in alphas)
            scrub = 0.0
            if a.tyres == 4:
                u = [math.cos(beta) - y * kappa for y in ys]
                u_h = 2 / (1 / u[0] + 1 / u[1])
                c_x = LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD * a.load / 4
                scrub = sum(c_x * ((u_h - ui) / ui) ** 2 * ui for ui in u)
            sides["inner" if (sign > 0) == left_inner else "outer"] = (lateral, scrub)
        out.append(sides)
    return out


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_outer_and_inner_wheels_by_hand_on_a_circle(tmp_path, sign):
    study, block, routes, cases, prob = setup(tmp_path, sign)
    r, lc = routes[0], cases[0]
    st = station_values(prob.x0, r, lc, block, study)
    beta, delta = float(st["beta"].ravel()[0]), float(st["steer"].ravel()[0])
    assert np.ptp(st["beta"]) == 0 and abs(delta) > math.radians(10)  # one steady state, a tight circle
    hand = by_hand(lc.vehicle, beta, delta, float(r.curvature[0]))
    got = [a.to_dict() for a in wheel_work(Stations(block, study), prob.x0, routes, cases)[(r.name, lc.name)]]
    totals = prob.totals_at(prob.x0, 4)[(r.name, lc.name)]
    for i, (g, h) in enumerate(zip(got, hand)):
        for side in ("outer", "inner"):
            assert g[side]["lateral"] == pytest.approx(h[side][0] * LENGTH, rel=1e-9)
            assert g[side]["twin_scrub"] == pytest.approx(h[side][1] * LENGTH, rel=1e-9, abs=1e-12)
        # the two sides sum to the axle's totals, lateral and longitudinal (traction, braking, twin scrub)
        assert g["outer"]["lateral"] + g["inner"]["lateral"] == pytest.approx(float(totals["lateral_work"][i]), rel=1e-9)
        assert g["outer"]["longitudinal"] + g["inner"]["longitudinal"] == pytest.approx(
            float(totals["longitudinal_work"][i]), rel=1e-9)
    # on a tight circle the outer wheels of the front axles slip more than the inner ones, and the twins scrub
    assert got[0]["outer"]["lateral"] != pytest.approx(got[0]["inner"]["lateral"], rel=1e-3)
    assert got[2]["outer"]["twin_scrub"] > 0 and got[2]["inner"]["twin_scrub"] > got[2]["outer"]["twin_scrub"]


def test_results_and_report_carry_the_wheels(tmp_path):
    import contextlib
    import io

    from optim.cli import run_main

    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(study_data(), sort_keys=False))
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert run_main([str(path), "--out", str(tmp_path / "out"), "--no-figures"]) == 0
    entry, = json.loads((tmp_path / "out" / "results.json").read_text())["route"]
    wheels = entry["wheel_friction_work"]
    assert [w["axle"] for w in wheels] == ["front1", "front2", "rear1", "rear2"]
    for w, a in zip(wheels, entry["axles"]):
        assert w["outer"]["lateral"] + w["inner"]["lateral"] == pytest.approx(a["lateral_friction_work"], rel=1e-9)
        assert w["outer"]["longitudinal_per_km"] == pytest.approx(w["outer"]["longitudinal"] / LENGTH * 1000, rel=1e-12)
    report = (tmp_path / "out" / "report.md").read_text()
    assert "| route | load case | axle | outer: lateral [kJ/km]" in report
