"""The relaxation bound of saturating tyres (``optim.analyses.bound._saturating``) is a lower bound: below the Magic
Formula wear of every steering tried by brute force, equal to a closed form where statics fix the forces,
refused where its premise (|Fy| <= C |alpha|) does not hold; and a saturating study's report calls the
convex bound the linear model's, never a bound of the saturating model."""
import json
import math
from dataclasses import replace

import numpy as np
import pytest
import yaml

from models.axles import on_tyre_model
from models.presets import heavy_passenger_vehicle_unequal, light_commercial_vehicle
from models.steady_state import vehicle_outputs
from models.tyres import MagicFormula
from models.tyres.data import TRUCK_315_80R22_5, VAN_225_75R16, shipped
from optim.analyses.bound import _saturating as bound_saturating
from optim.analyses.bound._engine import solve_bound
from optim.study import Maneuver, Objective

RADIUS = 200.0
SPEEDS = (40 / 3.6, 70 / 3.6, 100 / 3.6)


def circle(speeds=SPEEDS, radius=RADIUS):
    return Maneuver("fixed_path", tuple(speeds), None, radius)


@pytest.mark.parametrize("name", [TRUCK_315_80R22_5, VAN_225_75R16])
def test_the_premise_holds_on_a_dense_grid_for_the_shipped_files(name):
    """|Fy(alpha, Fz)| <= C(Fz) |alpha| (the curve stays inside its tangent at zero slip) and Fy alpha <= 0."""
    tyre = shipped(name)
    fnomin = tyre.c.FNOMIN
    alpha = np.linspace(-0.6, 0.6, 2401)
    for fz in np.linspace(0.1, 2.5, 13) * fnomin:
        fy = np.array([float(tyre.lateral_force(a, fz)) for a in alpha])
        c = float(tyre.cornering_stiffness(fz))
        assert np.all(np.abs(fy) <= c * np.abs(alpha) * (1 + 1e-12) + 1e-9)
        assert np.all(fy * alpha <= 1e-9)


def test_two_axles_statics_fix_the_forces_and_the_bound_is_the_closed_form():
    """A two-axle vehicle on a circle: F_f = M a_y b/L, F_r = M a_y a/L whatever the steering, so the bound is
    sum_k sum_i F_i^2/C_eff,i F_N,i/F_N0 with C_eff = 2 C(F_N,i/2) (no load transfer), and the model's
    Magic Formula wear is above it."""
    van = on_tyre_model(light_commercial_vehicle(), "magic_formula")
    man = circle()
    obj = Objective("total", (0, 1), (1.0,) * len(SPEEDS))
    got = bound_saturating.solve(van, man, obj)
    a, b = van.axles[0].x, -van.axles[1].x
    c = van.axles[0].tyre.c
    f_n0 = (van.axles[0].load + van.axles[1].load) / 2
    hand = 0.0
    for V in SPEEDS:
        ay = V * V / RADIUS
        for axle, share in zip(van.axles, (b / (a + b), a / (a + b))):
            F = van.mass * ay * share
            fz = axle.load / 2
            C = 2 * abs(c.PKY1) * c.FNOMIN * math.sin(2 * math.atan(fz / (c.PKY2 * c.FNOMIN)))
            hand += F * F / C * axle.load / f_n0
    assert got.status == "optimal" and got.fun == pytest.approx(hand, rel=1e-6)
    wear = vehicle_outputs(van, "fixed_path", RADIUS, SPEEDS)["wear"].sum()
    assert wear >= got.fun


@pytest.mark.parametrize("measure", ["total", "max_axle"])
def test_below_the_magic_formula_wear_of_every_steering_tried(measure):
    """The 4-axle vehicle with load transfer: a scan of the second axle's steer gain (fixed linkage) and the best
    gain chosen at each speed on its own (speed-dependent steering, total wear) all wear more than the bound."""
    veh = on_tyre_model(heavy_passenger_vehicle_unequal(), "magic_formula")
    obj = Objective(measure, (0, 1, 2, 3), (1.0,) * len(SPEEDS))
    got = bound_saturating.solve(veh, circle(), obj)
    assert got.status == "optimal" and np.isfinite(got.fun) and got.fun > 0
    per_speed = []
    for s2 in np.linspace(-0.5, 1.6, 43):
        o = vehicle_outputs(veh.with_axles(steer=[1.0, s2, 0.0, 0.0]), "fixed_path", RADIUS, SPEEDS)
        ok = np.all(o["residual"] <= 1e-9) and np.all(o["existence_margin"] > 0)
        if not ok:
            continue
        sums = o["wear"].sum(axis=1)
        value = sums.sum() if measure == "total" else sums.max()
        assert value >= got.fun
        per_speed.append(o["wear"].sum(axis=0))
    if measure == "total":
        assert np.min(per_speed, axis=0).sum() >= got.fun  # speed-dependent steering of front2
    # the relaxation's forces balance the path
    F = np.array(got.forces)
    x = np.array([a.x for a in veh.axles])
    np.testing.assert_allclose(F.sum(axis=1), [veh.mass * V * V / RADIUS for V in SPEEDS], rtol=1e-7)
    np.testing.assert_allclose(F @ x, 0.0, atol=1e-6 * veh.mass * 9.81)


@pytest.mark.parametrize("change, needle", [({"PHY1": 0.01}, "shifted"), ({"PEY1": 1.3}, "Ey ="), ({"PCY1": 2.4}, "Cy = 2.4")])
def test_no_bound_where_the_premise_fails(change, needle):
    truck = shipped(TRUCK_315_80R22_5)
    bad = MagicFormula(replace(truck.c, **change), file="bad.tir")
    veh = on_tyre_model(heavy_passenger_vehicle_unequal(), "magic_formula")
    veh = replace(veh, axles=tuple(replace(a, tyre=bad) for a in veh.axles))
    got = bound_saturating.solve(veh, circle(), Objective("total", (0, 1, 2, 3), (1.0,) * len(SPEEDS)))
    assert math.isnan(got.fun) and got.status == "not available" and needle in got.reason


def test_a_saturating_study_reports_the_linear_bound_as_the_linear_models(tmp_path):
    from optim import run

    # the reference below is the preset's small-angle linear model: the study pins it (the preset defaults to exact)
    spec = {"study": "sat_bound", "vehicle": {"preset": "heavy_passenger_vehicle_unequal", "tyre_model": "magic_formula",
                                              "kinematics": "small_angle"},
            "maneuver": {"kind": "fixed_path", "radius": RADIUS, "speeds_kmh": [40, 70, 100]},
            "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
            "objective": {"measure": "total"}, "bound": {}}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(spec))
    out = run(path, tmp_path / "out", {"figures": False}).out
    res = json.loads((out / "results.json").read_text())
    assert "bound" not in res  # no section that calls the linear bound a bound of this (saturating) study
    b = res["tyres"]["bounds"]
    opt = res["optimum"]
    lin_vehicle = on_tyre_model(heavy_passenger_vehicle_unequal(), "linear").with_axles(steer=[1.0, opt["design"]["steer[front2]"], 0, 0])
    obj = Objective("total", (0, 1, 2, 3), (1.0,) * 3)
    man = circle(tuple(v / 3.6 for v in (40, 70, 100)))
    assert b["linear"]["bound"] == pytest.approx(solve_bound(lin_vehicle, man, obj, measure="total").fun, rel=1e-6)
    lin_wear = vehicle_outputs(lin_vehicle, "fixed_path", RADIUS, man.speeds)["wear"].sum()
    assert b["linear"]["objective"]["optimum"] == pytest.approx(lin_wear, rel=1e-9)
    assert lin_wear >= b["linear"]["bound"]
    assert b["magic_formula"]["objective"]["optimum"] == pytest.approx(opt["objective"], rel=1e-9)
    assert b["magic_formula"]["objective"]["optimum"] >= b["magic_formula"]["bound"]
    report = (out / "report.md").read_text()
    assert "## Convex lower bound" not in report
    assert "nothing shows the linear bound to bound the saturating model" in report
