"""Crossfall and grade on a route station: gravity's component in the road plane carried by the tyres."""
import math

import casadi as ca
import numpy as np
import pytest

from models.presets import light_commercial_vehicle
from models.route import param_args, stations_function
from models.vehicle import GRAVITY

VEH = light_commercial_vehicle()
CX = ca.DM([1e5, 1e5])
DRIVE = ca.DM([0.0, 1.0])


def station(curvature, speed, crossfall=0.0, grade=0.0, accel=0.0, setup=None):
    f = stations_function(2, 1, setup)
    args = param_args(VEH.params(), CX, DRIVE, ca.DM([0.6, 0.4]), 0.0)
    return {k: np.array(v).ravel() for k, v in zip(f.name_out(), f(*args, curvature, speed, accel, crossfall, grade))}


@pytest.mark.parametrize("crossfall", [0.025, -0.04])
def test_crossfall_on_a_straight_is_m_g_sin_shared_by_the_axles(crossfall):
    """sum F = M g sin(atan c), shared as the yaw moment balance says: F_f = F b/L, F_r = F a/L."""
    out = station(0.0, 20.0, crossfall)
    a, b = VEH.axles[0].x, -VEH.axles[1].x
    total = VEH.mass * GRAVITY * math.sin(math.atan(crossfall))
    np.testing.assert_allclose(out["lateral_forces"], [total * b / (a + b), total * a / (a + b)], rtol=1e-10)
    assert np.all(out["lateral_work"] > 0)


def test_flat_straight_wears_nothing_sideways():
    assert np.all(station(0.0, 20.0)["lateral_work"] == 0)


@pytest.mark.parametrize("saturating", [False, True])
def test_banked_bend_at_its_balance_speed_needs_no_lateral_force(saturating):
    """A left-hand bend banked into the turn (crossfall c < 0): V^2 kappa = -g c balances it."""
    radius, c = 150.0, -0.06
    v = math.sqrt(-GRAVITY * c * radius)
    setup = None
    if saturating:
        from models.axles import on_tyre_model

        setup = on_tyre_model(VEH, "magic_formula").tyre_setup()
    out = station(1 / radius, v, c, setup=setup)
    np.testing.assert_allclose(out["lateral_forces"], 0.0, atol=1e-9)
    np.testing.assert_allclose(out["lateral_work"], 0.0, atol=1e-12)
    faster = station(1 / radius, 1.5 * v, c, setup=setup)
    flat = station(1 / radius, v, 0.0, setup=setup)
    assert abs(faster["lateral_forces"]).sum() > 0 and abs(flat["lateral_forces"]).sum() > 0


def test_grade_adds_m_g_sin_to_the_drive_force():
    grade = 0.05
    out = station(0.0, 15.0, grade=grade)
    force = VEH.mass * GRAVITY * math.sin(math.atan(grade))
    np.testing.assert_allclose(out["longitudinal_forces"], [0.0, force], rtol=1e-12)



def _magic_formula(vehicle):
    from models.axles import on_tyre_model

    return on_tyre_model(vehicle, "magic_formula")


def _station_of(vehicle, crossfall, drive, brake):
    """A straight at 20 m/s on crossfall c, saturating tyres (Newton-solved)."""
    setup = vehicle.tyre_setup()
    f = stations_function(vehicle.n_axles, 1, setup)
    args = param_args(vehicle.params(), ca.DM([1e5] * vehicle.n_axles), ca.DM(drive), ca.DM(brake), 0.0)
    out = {k: np.array(v).ravel() for k, v in zip(f.name_out(), f(*args, 0.0, 20.0, 0.0, crossfall, 0.0))}
    assert out["residual"] < 1e-9
    return setup, out


def _axle_force(setup, i, alpha, load, transfer, tyres, stiffness):
    """tyres/2 (Fy(alpha, Fz_out) + Fy(alpha, Fz_in)), each side's load spread over its tyres."""
    tyre, scale, half = setup.tyres[i], stiffness / setup.reference_stiffness[i], tyres / 2
    return half * sum(float(tyre.lateral_force(alpha, (load / 2 + s * transfer) / half, scale)) for s in (1, -1))


@pytest.mark.parametrize("crossfall", [0.03, -0.05])
def test_crossfall_on_a_straight_transfers_load_as_the_rigid_body_does(crossfall):
    """Rigid body, Magic Formula: each axle holds its statics share of M g sin(phi), its sides carry
    F_N/2 +- share M g sin(phi) h / T (the side force at the CG height, by hand), and its slip angle is the
    root of the axle force at those loads (brentq); without the transfer it would be measurably other."""
    from dataclasses import replace

    from scipy.optimize import brentq

    veh = _magic_formula(replace(VEH, cg_height=0.9))
    setup, out = _station_of(veh, crossfall, [0.0, 1.0], [0.6, 0.4])
    side = VEH.mass * GRAVITY * math.sin(math.atan(crossfall))
    a, b = VEH.axles[0].x, -VEH.axles[1].x
    loads = np.array([ax.load for ax in veh.axles])
    for i, (axle, held) in enumerate(zip(veh.axles, (side * b / (a + b), side * a / (a + b)))):
        transfer = loads[i] / loads.sum() * side * 0.9 / axle.track_width
        def residual(alpha, transfer=transfer):
            return _axle_force(setup, i, alpha, axle.load, transfer, axle.tyres, axle.cornering_stiffness) - held
        alpha = brentq(residual, -0.2, 0.2, xtol=1e-15)
        static = brentq(lambda al: residual(al, 0.0), -0.2, 0.2, xtol=1e-15)
        assert out["lateral_forces"][i] == pytest.approx(held, rel=1e-9)
        assert out["slip_angles"][i] == pytest.approx(alpha, rel=1e-8)
        assert abs(static - alpha) > 1e-4 * abs(alpha)


def test_crossfall_on_a_straight_transfers_load_as_the_roll_model_does():
    """Roll model (8x4 truck), Magic Formula: scipy solves the lateral and yaw balance on a straight with
    each axle's sides at F_N/2 +- the roll model's transfer at the side acceleration g sin(phi)."""
    from scipy.optimize import fsolve

    from models.presets import truck_8x4_laden
    from models.roll import state_function

    veh = _magic_formula(truck_8x4_laden())
    c = 0.04
    setup, out = _station_of(veh, c, [0.0, 0.0, 0.5, 0.5], [0.25] * 4)
    assert setup.roll is not None
    loads = np.array([a.load for a in veh.axles])
    x, s = np.array([a.x for a in veh.axles]), np.array([a.steer for a in veh.axles])
    demand = GRAVITY * math.sin(math.atan(c))
    transfer = np.array(state_function(setup.roll)(loads, veh.mass, demand)[0]).ravel()

    def forces(z):
        alpha = z[0] - s * z[1]
        return np.array([_axle_force(setup, i, alpha[i], loads[i], transfer[i], a.tyres, a.cornering_stiffness)
                         for i, a in enumerate(veh.axles)])

    def balance(z):
        F = forces(z)
        return [(F.sum() - veh.mass * demand) / (veh.mass * GRAVITY), (x @ F) / (veh.mass * GRAVITY)]

    z = fsolve(balance, [-0.002, 0.0], xtol=1e-14)
    np.testing.assert_allclose(out["slip_angles"], z[0] - s * z[1], rtol=1e-7, atol=1e-12)
