"""Newton-solved route stations at speed: every station's values are the robust homotopy's, whether the
fixed-step solve held there or the station fell back to the homotopy."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from models.route import stations_function
from optim.routes import newton
from tests.models.test_route_newton import KAPPA, SPEED, args_of, on_truck_tyres

KEYS = ("steer", "beta", "slip_angles", "lateral_forces", "longitudinal_forces", "lateral_work", "longitudinal_work",
        "wear")


def rows_of(kappa, speed):
    n = kappa.size
    return [kappa[None], speed[None], np.linspace(-1, 1, n)[None], np.full((1, n), 0.02), np.full((1, n), -0.03)]


def robust(vehicle, rows):
    f = stations_function(vehicle.n_axles, rows[0].shape[1], vehicle.tyre_setup())
    return {k: np.array(v) for k, v in zip(f.name_out(), f(*args_of(vehicle), *rows))}


def assert_same(got, ref):
    for key in KEYS:
        np.testing.assert_allclose(got[key], ref[key], rtol=1e-9, atol=1e-12 * np.abs(ref[key]).max(), err_msg=key)
    assert got["residual"].max() < 1e-12 and ref["residual"].max() < 1e-12


@pytest.mark.parametrize("steps", [newton.route_newton.STEPS, 1])
def test_station_values_are_the_homotopys_with_or_without_the_fallback(steps):
    """With the default steps every station holds; with one Newton step most fail the check and are solved
    again by the homotopy: either way the values are the homotopy's (crossfall, grade and acceleration too)."""
    vehicle = replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact")
    rows = rows_of(KAPPA, SPEED)
    got = newton.station_values(vehicle.tyre_setup(), vehicle.n_axles, args_of(vehicle), rows, compiled=False, steps=steps)
    assert_same(got, robust(vehicle, rows))
    curved = KAPPA != 0
    if steps == 1:
        assert not got["fast"][curved].any()
    else:
        assert got["fast"].all()


def test_compiled_stations_equal_the_virtual_machines():
    if not newton.can_compile():
        pytest.skip("no C compiler")
    vehicle = replace(light_commercial_vehicle(), kinematics="exact")
    rows = rows_of(KAPPA, SPEED)
    setup = vehicle.tyre_setup()
    got = newton.station_values(setup, vehicle.n_axles, args_of(vehicle), rows, compiled=True)
    assert got["fast"].all()
    assert_same(got, robust(vehicle, rows))


def test_route_totals_and_their_derivatives_are_the_homotopys():
    """The duty cycle's totals over stations solved at speed: value, gradient and Hessian in a steer gain
    equal those of the unrolled homotopy's graph, and central finite differences of its values."""
    import casadi as ca

    from models.route import PARAM_INPUTS, route_function

    vehicle = replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact")
    n, setup = KAPPA.size, vehicle.tyre_setup()
    rows = [ca.DM(r) for r in rows_of(KAPPA, SPEED)] + [ca.DM(np.full((1, n), 2.0))]
    d = ca.MX.sym("d")
    args = args_of(vehicle)
    steer = args[PARAM_INPUTS.index("steer")]
    args[PARAM_INPUTS.index("steer")] = ca.vertcat(steer[0], d, steer[2], steer[3])  # front2's gain the variable

    def graph(f):
        out = f(*args, *rows)
        total = ca.sum1(out[2]) + ca.sum1(out[1])  # the wear index and the longitudinal work over the route
        return ca.Function("g", [d], [total, ca.gradient(total, d), ca.hessian(total, d)[0], out[3]])

    fast, ref = graph(newton.route_function(setup, vehicle.n_axles, n)), graph(route_function(vehicle.n_axles, n, setup))
    d0, h = 0.7, 1e-4
    got, want = [float(v) for v in fast(d0)], [float(v) for v in ref(d0)]
    np.testing.assert_allclose(got[:3], want[:3], rtol=1e-9)
    assert got[3] < 1e-12
    values = [float(ref(d0 + k * h)[0]) for k in (-1, 0, 1)]
    assert got[1] == pytest.approx((values[2] - values[0]) / (2 * h), rel=1e-6)
    assert got[2] == pytest.approx((values[2] - 2 * values[1] + values[0]) / h**2, rel=1e-4)


def test_a_route_with_a_station_beyond_the_force_peak_keeps_the_homotopys_values():
    """A station with no steady state (40 m/s^2 on Magic Formula tyres) is not polished: the route's totals
    and its residual are the homotopy graph's, so the duty cycle's residual check refuses the design."""
    import casadi as ca

    from models.route import route_function

    vehicle = replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact")
    kappa, speed = np.array([1 / 40.0, 1 / 40.0, 1 / 80.0]), np.array([10.0, 40.0, 12.0])
    rows = [ca.DM(r) for r in rows_of(kappa, speed)] + [ca.DM(np.ones((1, 3)))]
    setup, n_ax = vehicle.tyre_setup(), vehicle.n_axles
    got = newton.route_function(setup, n_ax, 3)(*args_of(vehicle), *rows)
    want = route_function(n_ax, 3, setup)(*args_of(vehicle), *rows)
    assert float(want[3]) > 1e-6
    for g, w in zip(got, want):
        np.testing.assert_allclose(np.array(g), np.array(w), rtol=1e-9)
