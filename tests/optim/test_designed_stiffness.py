"""A cornering-stiffness design variable on Magic Formula axles scales Ky, and the optimum's vehicle keeps it:
re-evaluated on its own, the optimum's vehicle wears what the solver's objective says, and that wear equals
the steady state solved by scipy's fsolve on the PAC2002 formula and the load-transfer contract typed in here."""
import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from models.presets import heavy_passenger_vehicle_unequal
from models.steady_state import vehicle_outputs
from optim.pipeline import load_study, solve

SPEEDS_KMH = [40, 80]
RADIUS = 200.0

# models/tyres/data/truck_315_80R22_5.tir (PHY*, PVY*, PEY2 are 0 in the file; every L* scaling factor 1)
FNOMIN, PCY1, PDY1, PDY2, PEY1, PEY3, PKY1, PKY2 = 35000.0, 1.5874, 0.73957, -0.0750, 0.3756, 0.2917, -10.289, 3.3343


def fy(alpha, fz, k):
    """PAC2002 pure side slip of one tyre, camber 0, with Ky multiplied by k."""
    dfz = (fz - FNOMIN) / FNOMIN
    dy = (PDY1 + PDY2 * dfz) * fz
    ey = PEY1 * (1 - PEY3 * np.sign(alpha))
    by = k * PKY1 * FNOMIN * np.sin(2 * np.arctan(fz / (PKY2 * FNOMIN))) / (PCY1 * dy)
    x = by * alpha
    return dy * np.sin(PCY1 * np.arctan(x - ey * (x - np.arctan(x))))


def hand_total_wear(veh, scales, steer2):
    """Total friction work sum_k sum_i (-F_i alpha_i) F_N,i / F_N0 on the circle, from fsolve (Ab = S = 1)."""
    x = np.array([a.x for a in veh.axles])
    FN = np.array([a.load for a in veh.axles])
    n = np.array([a.tyres for a in veh.axles])
    T = np.array([a.track_width for a in veh.axles])
    s = np.array([1.0, steer2, 0.0, 0.0])
    M, h, FN0 = veh.mass, veh.cg_height, FN.mean()
    total = 0.0
    for kmh in SPEEDS_KMH:
        V = kmh / 3.6
        omega, ay = V / RADIUS, V * V / RADIUS

        def forces(z):
            alpha = z[0] + x * omega / V - s * z[1]
            dF = FN / FN.sum() * M * ay * h / T  # the rigid body (load_transfer: rigid), static-load share
            side = n / 2
            return alpha, side * (fy(alpha, (FN / 2 + dF) / side, scales) + fy(alpha, (FN / 2 - dF) / side, scales))

        def r(z):
            _, F = forces(z)
            return [(F.sum() - M * ay) / (M * 9.81), (x @ F) / (M * 9.81)]

        z = fsolve(r, [0.0, 7.0 / RADIUS], xtol=1e-13)
        assert np.max(np.abs(r(z))) < 1e-10
        alpha, F = forces(z)
        total += float(np.sum(-F * alpha * FN / FN0))
    return total


VARIABLES = [
    ({"name": "cornering_stiffness_scale", "bounds": [0.8, 1.3]}, lambda d: np.full(4, d["cornering_stiffness_scale"])),
    ({"name": "cornering_stiffness", "axle": "front1", "bounds": [2e5, 6e5]},
     lambda d: np.array([d["cornering_stiffness[front1]"] / C_FRONT, 1.0, 1.0, 1.0])),
]
C_FRONT = 2 * abs(PKY1) * FNOMIN * math.sin(2 * math.atan(5800 * 9.81 / 2 / (PKY2 * FNOMIN)))  # 5.8 t on 2 tyres


@pytest.mark.parametrize("variable, scales_of", VARIABLES, ids=["scale", "front1"])
def test_optimum_vehicle_keeps_the_designed_stiffness_of_magic_formula_axles(variable, scales_of):
    study = load_study({
        "study": "stiff", "vehicle": {"preset": "heavy_passenger_vehicle_unequal", "tyre_model": "magic_formula",
                                     # the hand calculation's model: small-angle slip, rigid body (not the preset's exact, roll)
                                     "kinematics": "small_angle", "load_transfer": "rigid"},
        "maneuver": {"kind": "fixed_path", "radius": RADIUS, "speeds_kmh": SPEEDS_KMH},
        "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}, variable]},
        "objective": {"measure": "total"}})
    opt = solve(study).optimum
    assert opt.solver.status == "Solve_Succeeded"
    scales = scales_of(opt.design)
    assert np.max(np.abs(scales - 1)) > 0.2  # the stiffness moved (to a bound): the test can see a lost scale
    veh = opt.vehicle
    # the optimum's vehicle re-evaluated on its own: its wear is the solver's objective
    again = vehicle_outputs(veh, "fixed_path", RADIUS, study.maneuver.speeds)
    assert float(np.sum(again["wear"])) == pytest.approx(opt.objective, rel=1e-9)
    assert opt.evaluation.objective == pytest.approx(opt.objective, rel=1e-9)
    # ... and is the steady state fsolve finds on the formula with Ky scaled by the design
    hand = hand_total_wear(heavy_passenger_vehicle_unequal(), scales, opt.design["steer[front2]"])
    assert opt.objective == pytest.approx(hand, rel=1e-7)
    # without the scale the wear would differ by far more than the tolerances above
    assert abs(hand_total_wear(heavy_passenger_vehicle_unequal(), np.ones(4), opt.design["steer[front2]"]) / hand - 1) > 0.05
    # each axle's small-slip stiffness at its static load is the scaled closed form, and results say so
    for a, k in zip(veh.axles, scales):
        fz = a.load / a.tyres
        closed = a.tyres * k * abs(PKY1) * FNOMIN * math.sin(2 * math.atan(fz / (PKY2 * FNOMIN)))
        assert a.cornering_stiffness == pytest.approx(closed, rel=1e-9)
        described = veh.to_dict()["axles"][veh.axles.index(a)]["tyre"]
        assert described["model"] == "magic_formula"
        assert described.get("stiffness_scale", 1.0) == pytest.approx(k, rel=1e-9)


def test_the_tyres_stage_twin_of_a_linear_stiffness_design_carries_the_scale():
    """On the linear model the design's stiffness also reaches the linearised tyres' saturating twin."""
    study = load_study({
        "study": "stiff_lin", "vehicle": {"preset": "heavy_passenger_vehicle_unequal", "load_transfer": "rigid",
                                          "kinematics": "small_angle"},  # the hand calculation's small-angle slip
        "maneuver": {"kind": "fixed_path", "radius": RADIUS, "speeds_kmh": SPEEDS_KMH},
        "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]},
                                 {"name": "cornering_stiffness_scale", "bounds": [0.8, 1.3]}]},
        "objective": {"measure": "total"}})
    opt = solve(study).optimum
    k = opt.design["cornering_stiffness_scale"]
    from models.axles import on_tyre_model

    twin = on_tyre_model(opt.vehicle, "magic_formula")
    base = heavy_passenger_vehicle_unequal()
    for a, b in zip(twin.axles, base.axles):
        assert a.cornering_stiffness == pytest.approx(k * b.cornering_stiffness, rel=1e-9)
    hand = hand_total_wear(base, np.full(4, k), opt.design["steer[front2]"])
    again = vehicle_outputs(twin, "fixed_path", RADIUS, study.maneuver.speeds)
    assert float(np.sum(again["wear"])) == pytest.approx(hand, rel=1e-7)
