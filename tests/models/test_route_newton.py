"""Route stations by a fixed number of Newton steps from the linear start: the same steady states as
the robust homotopy, and as the balance of forces and moments written out here and solved by fsolve."""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import fsolve

from models import _route_newton as route_newton
from models.axles import default_drive_split
from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from models.route import param_args, stations_function
from models.tyres import MagicFormula, parse

DATA = Path(__file__).resolve().parents[2] / "models" / "tyres" / "data"
G = 9.81


def on_truck_tyres(vehicle):
    tyre = MagicFormula(parse((DATA / "truck_315_80R22_5.tir").read_text()))
    axles = [replace(a, tyre=tyre, cornering_stiffness=a.tyres * float(tyre.cornering_stiffness(a.load / a.tyres)))
             for a in vehicle.axles]
    return replace(vehicle, axles=tuple(axles))


def two_track(vehicle, track):
    return replace(vehicle, kinematics="exact", model="two_track",
                   axles=tuple(replace(a, track_width=track) for a in vehicle.axles))


VEHICLES = {
    "linear, single track": replace(heavy_passenger_vehicle(), kinematics="exact"),
    "Magic Formula, single track": replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact"),
    "Magic Formula, small angles": on_truck_tyres(heavy_passenger_vehicle()),
    "linear, two track": two_track(light_commercial_vehicle(), 1.6),
    "Magic Formula, two track": two_track(on_truck_tyres(heavy_passenger_vehicle()), 2.0),
}
# stations from a tight corner at standstill to 3.5 m/s^2 on wide bends, both directions, on straights
KAPPA = np.array([1 / 8.0, -1 / 12.0, 1 / 30.0, -1 / 60.0, 1 / 200.0, 0.0, 1 / 60.0, -1 / 500.0])
SPEED = np.array([0.0, 2.0, 6.0, 12.0, 24.0, 20.0, 14.5, 30.0])


def args_of(vehicle):
    loads = np.array([a.load for a in vehicle.axles])
    return param_args(vehicle.params(), ca.DM(17.7 * loads), ca.DM(default_drive_split(vehicle)),
                      ca.DM(loads / loads.sum()), 0.006)


def solve_both(vehicle, kappa=KAPPA, speed=SPEED):
    n = kappa.size
    rows = [kappa[None], speed[None], np.full((1, n), 0.3), np.zeros((1, n)), np.zeros((1, n))]
    setup = vehicle.tyre_setup()
    robust = stations_function(vehicle.n_axles, n, setup)
    fast = route_newton.stations_function(setup, n)
    args = args_of(vehicle)
    r = {k: np.array(v) for k, v in zip(robust.name_out(), robust(*args, *rows))}
    f = {k: np.array(v) for k, v in zip(fast.name_out(), fast(*args, *rows))}
    return r, f


@pytest.mark.parametrize("name", list(VEHICLES))
def test_fixed_steps_reach_the_homotopys_steady_state(name):
    r, f = solve_both(VEHICLES[name])
    ok = route_newton.converged(f["residual"].ravel(), f["branch"].ravel(), f["step"].ravel())
    assert ok.all(), (name, f["residual"], f["branch"], f["step"])
    assert r["residual"].max() < 1e-12
    for key in ("steer", "beta", "slip_angles", "lateral_forces", "longitudinal_forces", "lateral_work",
                "longitudinal_work", "wear"):
        scale = np.abs(r[key]).max()
        np.testing.assert_allclose(f[key], r[key], rtol=1e-9, atol=1e-12 * scale, err_msg=key)


def balance_fsolve(vehicle, kappa, speed, guess):
    """(beta, delta) of the exact single-track steady state, no load transfer, from the vector balance:
    each axle's velocity V (cos b, sin b) + omega x (x, 0), omega = V kappa, its lateral force (linear
    stiffness or tyre file at the static load) and the traction T on the driven axles along their
    wheels, turned into vehicle axes; the acceleration V^2 kappa normal to the velocity."""
    V = max(speed, 1e-9)
    omega = V * kappa
    drive = np.array(default_drive_split(vehicle), float)

    def force(a, alpha):
        if isinstance(a.tyre, MagicFormula):
            return a.tyres * float(a.tyre.lateral_force(alpha, a.load / a.tyres))
        return -a.cornering_stiffness * alpha

    def residual(z):
        beta, delta, T = z
        total, moment = np.zeros(2), 0.0
        for a, d in zip(vehicle.axles, drive):
            w = V * np.array([math.cos(beta), math.sin(beta)]) + omega * np.array([0.0, a.x])
            angle = a.steer * delta
            alpha = math.atan2(w[1], w[0]) - angle
            rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
            f = rot @ np.array([d * T, force(a, alpha)])
            total += f
            moment += a.x * f[1]
        accel = V**2 * kappa * np.array([-math.sin(beta), math.cos(beta)])
        return [*(total - vehicle.mass * accel) / (vehicle.mass * G), moment / (vehicle.mass * G)]

    z, _, _, msg = fsolve(residual, guess, xtol=1e-14, full_output=True)
    assert max(abs(np.array(residual(z)))) < 1e-11, msg
    return z


@pytest.mark.parametrize("name", ["linear, single track", "Magic Formula, single track"])
def test_fixed_steps_are_the_vector_balance_solved_by_fsolve(name):
    vehicle = replace(VEHICLES[name], cg_height=0.0, load_transfer=None)  # the balance above has no load transfer
    kappa, speed = np.array([1 / 10.0, -1 / 40.0, 1 / 120.0]), np.array([1.0, 9.0, 18.0])
    _, f = solve_both(vehicle, kappa, speed)
    for k in range(kappa.size):
        beta, delta, _ = balance_fsolve(vehicle, kappa[k], speed[k], [f["beta"][0, k], f["steer"][0, k], 0.0])
        assert f["beta"][0, k] == pytest.approx(beta, abs=1e-10)
        assert f["steer"][0, k] == pytest.approx(delta, abs=1e-10)


def test_a_station_beyond_the_force_peak_fails_the_check():
    """Magic Formula tyres past their friction limit: no steady state on the linear branch, and the check
    refuses whatever the fixed steps reach (the robust homotopy leaves a large residual there too)."""
    vehicle = VEHICLES["Magic Formula, single track"]
    kappa, speed = np.array([1 / 40.0, 1 / 40.0]), np.array([10.0, 40.0])  # 2.5 and 40 m/s^2
    r, f = solve_both(vehicle, kappa, speed)
    ok = route_newton.converged(f["residual"].ravel(), f["branch"].ravel(), f["step"].ravel())
    assert ok.tolist() == [True, False]
    assert r["residual"][0, 1] > 1e-6
