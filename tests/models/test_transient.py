"""Step response against independent references.

- steady state: ``models.steady_state.outputs`` (closed-form Cramer solve);
- the time history: scipy's adaptive Runge-Kutta (``solve_ivp``, DOP853 at
  rtol 1e-12) on the seed's Eq. 12-13 typed in by hand, with the friction
  power integrated as extra states for the cumulative wear;
- a case done by hand: a neutral-steer 2-axle vehicle whose yaw inertia is
  chosen so that the rear slip angle is one exponential,
  alpha_r(t) = alpha_ss (1 - e^{-p t}), so its cumulative wear is
  w V alpha_ss^2 [T - 2 (1 - e^{-pT})/p + (1 - e^{-2pT})/(2p)];
  checked for the exact (Van Loan) result and for a trapezoid of the power.
"""
import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, solve_ivp

from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from models.steady_state import outputs
from models.transient import settling_time, step_response
from models.vehicle import Axle, Vehicle

PRESETS = [light_commercial_vehicle, heavy_passenger_vehicle]


def num(v):
    return np.array(v, dtype=float).ravel()


@pytest.mark.parametrize("make", PRESETS)
@pytest.mark.parametrize("kmh", [20.0, 75.0, 100.0])
def test_settles_to_the_steady_state_solve(make, kmh):
    veh = make()
    V, delta = kmh / 3.6, np.radians(1.0)
    T = 3 * settling_time(veh, V, 1e-6)
    r = step_response(veh, V, delta, [0.0, T])
    ss = outputs(veh.params(), "step_steer", delta, V)
    assert r.beta[-1] == pytest.approx(float(ss["beta"]), rel=1e-9)
    assert r.yaw_rate[-1] == pytest.approx(float(ss["yaw_rate"]), rel=1e-9)
    assert r.lateral_acceleration[-1] == pytest.approx(float(ss["lateral_acceleration"]), rel=1e-9)
    np.testing.assert_allclose(r.slip_angles[-1], num(ss["slip_angles"]), rtol=1e-8)
    np.testing.assert_allclose(r.lateral_forces[-1], num(ss["lateral_forces"]), rtol=1e-8)
    # per metre travelled, settled: the steady-state wear index at S = 1 m
    np.testing.assert_allclose(r.wear_per_metre[-1], num(ss["wear"]), rtol=1e-8)
    # starts from rest of the transient: straight running, no slip on unsteered axles
    assert r.beta[0] == 0 and r.yaw_rate[0] == 0
    np.testing.assert_allclose(r.slip_angles[0], [-a.steer * delta for a in veh.axles], atol=1e-15)
    assert np.all(r.cumulative_wear[0] == 0)


def seed_rhs(veh, V, delta):
    """Eq. 12 with Eq. 13's entries written out per axle (sums over axles by hand)."""
    M, I = veh.mass, veh.yaw_inertia
    C = [a.cornering_stiffness for a in veh.axles]
    x = [a.x for a in veh.axles]
    s = [a.steer for a in veh.axles]
    w = [a.cornering_stiffness * a.load / veh.resolved_reference_load for a in veh.axles]

    def rhs(t, y):
        beta, r = y[0], y[1]
        alpha = [beta + xi * r / V - si * delta for xi, si in zip(x, s)]
        F = [-Ci * ai for Ci, ai in zip(C, alpha)]
        dbeta = sum(F) / (M * V) - r  # M V (beta' + r) = sum F
        dr = sum(xi * Fi for xi, Fi in zip(x, F)) / I  # I r' = sum x F
        return [dbeta, dr] + [wi * ai**2 * V for wi, ai in zip(w, alpha)]

    return rhs


@pytest.mark.parametrize("make,kmh", [(light_commercial_vehicle, 60.0), (heavy_passenger_vehicle, 75.0)])
def test_matches_solve_ivp(make, kmh):
    veh = make()
    V, delta = kmh / 3.6, np.radians(1.0)
    t = np.linspace(0.0, 4.0, 81)
    sol = solve_ivp(seed_rhs(veh, V, delta), (0, t[-1]), np.zeros(2 + veh.n_axles), method="DOP853",
                    t_eval=t, rtol=1e-12, atol=1e-16)
    assert sol.success
    r = step_response(veh, V, delta, t)
    scale_z = np.abs(sol.y[:2]).max(axis=1)
    np.testing.assert_allclose(r.beta, sol.y[0], rtol=0, atol=1e-9 * scale_z[0])
    np.testing.assert_allclose(r.yaw_rate, sol.y[1], rtol=0, atol=1e-9 * scale_z[1])
    np.testing.assert_allclose(r.cumulative_wear, sol.y[2:].T, rtol=1e-8, atol=1e-9 * sol.y[2:].max())


def hand_vehicle():
    """a = b = 1 m, C_f = C_r = 5e4 N/rad (C1 = 0), M = 1000 kg, V = 10 m/s.

    p = C0/(M V) = 10 1/s, q = C2/(I V); alpha_r has no e^{-qt} term when
    q - p = V/b, i.e. 1/I = 1/M + V^2/(2 C) = 0.002: I = 500 kg m^2.
    """
    return Vehicle(1000.0, 500.0, (Axle("front", 1.0, 5.0e4, 4905.0, 1.0), Axle("rear", -1.0, 5.0e4, 4905.0, 0.0)),
                   reference_load=9810.0)


def test_rear_slip_and_cumulative_wear_by_hand():
    """alpha_ss = -M V^2 delta a /(L^2 C) = -0.01 rad at delta = 0.02 rad; w = C F_N/F_N0 = 2.5e4 N/rad,
    power_ss = w alpha^2 V = 25 W; at T = 1 s the cumulative wear is
    25 (1 - 0.2 (1 - e^-10) + 0.05 (1 - e^-20)) = 21.2502270 N m."""
    veh, V, delta, p = hand_vehicle(), 10.0, 0.02, 10.0
    t = np.linspace(0.0, 1.0, 401)  # 40 points per time constant (0.1 s); every point is checked against the hand values
    r = step_response(veh, V, delta, t)
    np.testing.assert_allclose(r.slip_angles[:, 1], -0.01 * (1 - np.exp(-p * t)), rtol=1e-10, atol=1e-15)

    def hand(T):
        return 25.0 * (T - 2 * (1 - np.exp(-p * T)) / p + (1 - np.exp(-2 * p * T)) / (2 * p))

    assert hand(1.0) == pytest.approx(21.2502270, rel=1e-8)
    np.testing.assert_allclose(r.cumulative_wear[:, 1], hand(t), rtol=1e-10, atol=1e-13)
    trap = cumulative_trapezoid(r.wear_power[:, 1], t, initial=0.0)
    # trapezoid error <= h^2/12 * int |P''| dt: h = 2.5e-3 s gives at most 6e-6 relative
    np.testing.assert_allclose(trap[-1], hand(1.0), rtol=1e-5)
    assert r.wear_power[-1, 1] == pytest.approx(25.0 * (1 - np.exp(-p)) ** 2, rel=1e-10)


def test_negative_time_is_rejected():
    with pytest.raises(ValueError):
        step_response(hand_vehicle(), 10.0, 0.02, [-1.0, 0.0])
