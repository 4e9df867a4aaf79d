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

