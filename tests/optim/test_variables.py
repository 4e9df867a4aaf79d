"""Geometry variables on other layouts: ``tandem_shift`` and the generalised ``Ld``, against hand-computed
positions and loads (the documented load-sharing rule solved here as its own small least-squares problem)."""
import math

import numpy as np
import pytest

from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from models.vehicle import GRAVITY, Axle, Vehicle
from optim.core._design import vehicle_at
from optim.study import Variable
from optim.variables._groups import rear_group


def truck() -> Vehicle:
    """An 18 t 3-axle truck: one steered front axle, a rear tandem (1.3 m spread), tandem axles loaded equally."""
    mass, xf, x1, x2 = 18000.0, 3.4, -1.0, -2.3
    # vertical: Ff + 2 F = M g; pitch about the CG: xf Ff + (x1 + x2) F = 0
    F = mass * GRAVITY / (2 - (x1 + x2) / xf)
    Ff = -(x1 + x2) * F / xf
    axles = (Axle("front", xf, 250e3, Ff, 1.0), Axle("rear1", x1, 400e3, F, 0.0), Axle("rear2", x2, 400e3, F, 0.0))
    return Vehicle(mass=mass, yaw_inertia=120e3, axles=axles, name="truck")


def hand_loads(mass, x, load_ref):
    """min sum((F - F0)/F0)^2 s.t. sum F = M g, sum x F = 0, solved from its KKT system with numpy."""
    x, F0 = np.asarray(x, float), np.asarray(load_ref, float)
    n = len(x)
    H = np.diag(2.0 / F0**2)
    A = np.vstack([np.ones(n), x])
    K = np.block([[H, A.T], [A, np.zeros((2, 2))]])
    rhs = np.concatenate([2.0 / F0, [mass * GRAVITY, 0.0]])  # gradient of the objective at F = 0 is -2/F0
    return np.linalg.solve(K, rhs)[:n]


def positions(v):
    return np.array([a.x for a in v.axles])


def loads(v):
    return np.array([a.load for a in v.axles])


def test_rear_group_is_the_axles_behind_the_cg():
    assert rear_group(truck()) == [1, 2]
    assert rear_group(heavy_passenger_vehicle()) == [2, 3]
    assert rear_group(light_commercial_vehicle()) == [1]


def test_tandem_shift_moves_the_rear_tandem_as_a_unit_and_rederives_loads():
    v, shift = truck(), 0.4
    moved = vehicle_at(v, [Variable("tandem_shift", None, (-1.0, 1.0))], [shift])
    x0 = positions(v)
    np.testing.assert_allclose(positions(moved), [x0[0], x0[1] - shift, x0[2] - shift], rtol=0, atol=1e-12)
    assert moved.axles[1].x - moved.axles[2].x == pytest.approx(1.3, abs=1e-12)  # the tandem keeps its spread
    np.testing.assert_allclose(loads(moved), hand_loads(v.mass, positions(moved), loads(v)), rtol=1e-10)
    # the tandem moved back: the front axle carries more (pitch equilibrium)
    assert moved.axles[0].load > v.axles[0].load
    assert sum(loads(moved)) == pytest.approx(v.mass * GRAVITY, rel=1e-12)
    assert positions(moved) @ loads(moved) == pytest.approx(0.0, abs=1e-6)


def test_ld_on_a_three_axle_truck_moves_the_tandem_not_only_rear1():
    v = truck()
    ld = 4.0 + 0.5  # front to rear1 is 4.4 m as given
    moved = vehicle_at(v, [Variable("Ld", None, (1.0, 9.0))], [ld])
    x0 = positions(v)
    expected = [x0[0], x0[0] - ld, x0[0] - ld - 1.3]  # rear1 at x_1 - Ld, rear2 keeps the 1.3 m spread behind it
    np.testing.assert_allclose(positions(moved), expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(loads(moved), hand_loads(v.mass, expected, loads(v)), rtol=1e-10)


def test_ld_on_four_axles_moves_only_the_second_front_axle():
    v = heavy_passenger_vehicle()
    x0 = positions(v)
    ld = (x0[0] - x0[1]) + 0.25
    moved = vehicle_at(v, [Variable("Ld", None, (0.5, 4.0))], [ld])
    np.testing.assert_allclose(positions(moved), [x0[0], x0[0] - ld, x0[2], x0[3]], rtol=0, atol=1e-12)
    np.testing.assert_allclose(loads(moved), hand_loads(v.mass, positions(moved), loads(v)), rtol=1e-10)


def test_ld_and_tandem_shift_on_two_axles_are_the_wheelbase_and_statics():
    v = light_commercial_vehicle()
    x0 = positions(v)
    wb = (x0[0] - x0[1]) * 1.1
    moved = vehicle_at(v, [Variable("Ld", None, (1.0, 6.0))], [wb])
    xf, xr = x0[0], x0[0] - wb
    np.testing.assert_allclose(positions(moved), [xf, xr], atol=1e-12)
    # two axles: statics alone fixes the loads, F_f = M g (-x_r) / (x_f - x_r)
    assert moved.axles[0].load == pytest.approx(v.mass * GRAVITY * -xr / (xf - xr), rel=1e-12)
    assert math.isclose(moved.axles[1].load, v.mass * GRAVITY * xf / (xf - xr), rel_tol=1e-12)
