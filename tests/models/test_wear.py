"""Wear indices (seed Eqs. 5, 11) by hand, and exact derivatives of the wear against finite differences."""
import casadi as ca
import numpy as np
import pytest

from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from models.steady_state import OUTPUTS, model_function, outputs
from models.vehicle import Axle, Vehicle
from models.wear import longitudinal_friction_work, wear_index


def test_wear_index_by_hand():
    """W = Ab C alpha^2 S F_N/F_N0.

    C = 1e5 N/rad, alpha = 0.01 rad, S = 1000 m, F_N = 12 kN, F_N0 = 10 kN, Ab = 2e-9 1/N:
    C alpha^2 = 10 N; times S = 1e4 N m; times 1.2 = 1.2e4 N m; times Ab = 2.4e-5.
    """
    assert wear_index(1.0e5, 0.01, 12000.0, 10000.0, abrasion=2e-9, distance=1000.0) == pytest.approx(2.4e-5, rel=1e-14)


def test_wear_index_defaults_give_friction_work_per_metre():
    """Ab = 1 and S = 1 m at the reference load: W = |F_y alpha| with F_y = -C alpha (Eq. 9 per metre)."""
    C, alpha = 2.0e5, -0.005
    F_y = -C * alpha  # 1000 N
    assert wear_index(C, alpha, 5000.0, 5000.0) == pytest.approx(abs(F_y * alpha), rel=1e-14)  # 5 N m


def test_wear_index_is_elementwise_on_numpy_and_casadi():
    """Per-axle arrays in, per-axle wear out; the sign of alpha does not matter."""
    C = np.array([1.0e5, 2.0e5, 3.0e5])
    alpha = np.array([0.01, -0.01, 0.002])
    load = np.array([1.0e4, 2.0e4, 3.0e4])
    # 1e5*1e-4*1 = 10 ; 2e5*1e-4*2 = 40 ; 3e5*4e-6*3 = 3.6
    expected = [10.0, 40.0, 3.6]
    np.testing.assert_allclose(wear_index(C, alpha, load, 1.0e4), expected, rtol=1e-14)
    got = wear_index(ca.DM(C), ca.DM(alpha), ca.DM(load), 1.0e4)
    np.testing.assert_allclose(np.array(got).ravel(), expected, rtol=1e-14)


def test_longitudinal_friction_work_eq5():
    """L_a = F_x beta_x S: driving 2 kN at 5 % slip over 1 km is 1e5 N m;
    braking -3 kN at -10 % slip over 10 m is +3000 N m (work is non-negative)."""
    assert longitudinal_friction_work(2000.0, 0.05, 1000.0) == pytest.approx(1.0e5, rel=1e-14)
    assert longitudinal_friction_work(-3000.0, -0.10, 10.0) == pytest.approx(3000.0, rel=1e-14)
    assert longitudinal_friction_work(2000.0, 0.05) == pytest.approx(100.0, rel=1e-14)


def test_step_steer_wear_of_a_neutral_steer_vehicle_by_hand():
    """Whole chain by hand: m = 1000 kg, a = b = 1 m, C_f = C_r = 5e4 N/rad (neutral steer),
    V = 10 m/s, delta = 0.02 rad.

    K = 0 so omega = V delta / L = 0.1 rad/s; lateral balance C0 beta + (C1/V + M V) omega = D0 delta
    reads 1e5 beta + 1e4 * 0.1 = 5e4 * 0.02, so beta = 0. Slip angles alpha_f = 0 + 1 * 0.1/10 - 0.02
    = -0.01 and alpha_r = 0 - 0.01 = -0.01 rad; forces 500 N each (sum 1000 N = M V omega).
    Loads 4905 N each, F_N0 = 9810 N (explicit): W_i = 5e4 * 1e-4 * 0.5 * S = 2.5 N m per metre,
    so 250 N m over S = 100 m.
    """
    veh = Vehicle(
        mass=1000.0,
        yaw_inertia=1000.0,
        axles=(Axle("front", 1.0, 5.0e4, 4905.0, 1.0), Axle("rear", -1.0, 5.0e4, 4905.0, 0.0)),
        reference_load=9810.0,
    )
    out = outputs(veh.params(), "step_steer", 0.02, 10.0, distance=100.0)
    assert float(out["yaw_rate"]) == pytest.approx(0.1, rel=1e-12)
    assert abs(float(out["beta"])) < 1e-15
    np.testing.assert_allclose(np.array(out["slip_angles"]).ravel(), [-0.01, -0.01], rtol=1e-12)
    np.testing.assert_allclose(np.array(out["lateral_forces"]).ravel(), [500.0, 500.0], rtol=1e-12)
    np.testing.assert_allclose(np.array(out["wear"]).ravel(), [250.0, 250.0], rtol=1e-12)


def test_default_reference_load_is_mean_axle_load():
    """F_N0 defaults to the mean static axle load: a lighter axle gets proportionally less wear."""
    veh = Vehicle(1000.0, 1000.0, (Axle("f", 1.0, 5.0e4, 3000.0, 1.0), Axle("r", -1.0, 5.0e4, 6810.0, 0.0)))
    out = outputs(veh.params(), "step_steer", 0.02, 10.0)
    # alpha = -0.01 on both axles as above; F_N0 = 4905 N
    np.testing.assert_allclose(
        np.array(out["wear"]).ravel(), [5.0 * 3000.0 / 4905.0, 5.0 * 6810.0 / 4905.0], rtol=1e-12
    )


# --- derivatives ---------------------------------------------------------------------------

DERIVATIVE_CASES = [
    ("light", "step_steer", np.radians(1.0), 20.0),
    ("light", "fixed_path", 80.0, 20.0),
    ("heavy", "step_steer", np.radians(1.0), 20.8),
    ("heavy", "fixed_path", 60.0, 15.0),
]


def _perturbed(vehicle):
    """Break the presets' symmetries (equal loads and stiffnesses) so every derivative is generic."""
    n = vehicle.n_axles
    rng = np.random.default_rng(7)
    f = 1 + 0.05 * rng.standard_normal((3, n))
    return vehicle.with_axles(
        cornering_stiffness=[a.cornering_stiffness * f[0, i] for i, a in enumerate(vehicle.axles)],
        load=[a.load * f[1, i] for i, a in enumerate(vehicle.axles)],
        x=[a.x + 0.05 * rng.standard_normal() for a in vehicle.axles],
    )


@pytest.mark.parametrize("name, kind, value, speed", DERIVATIVE_CASES)
def test_wear_jacobian_matches_central_finite_differences(name, kind, value, speed):
    """d W_i / d (x, C, s, F_N, M, I, F_N0) from ca.jacobian on SX symbols equals central
    differences to ~1e-6, compared as sensitivities to relative parameter changes."""
    veh = _perturbed(light_commercial_vehicle() if name == "light" else heavy_passenger_vehicle())
    n = veh.n_axles
    p = veh.params()
    blocks = [("x", n), ("cornering_stiffness", n), ("steer", n), ("load", n), ("mass", 1), ("yaw_inertia", 1), ("reference_load", 1)]
    syms = [ca.SX.sym(k, m) for k, m in blocks]
    z = ca.vertcat(*syms)
    res = model_function(n, kind)(*syms, speed, value, 1.0, 1.0)
    wear = res[OUTPUTS.index("wear")]
    f = ca.Function("f", [z], [wear, ca.jacobian(wear, z)])

    z0 = np.concatenate([np.array(getattr(p, k), dtype=float).ravel() for k, _ in blocks])
    # scale of each parameter: steer gains O(1) (some are 0), positions ~1 m, the rest their own size
    scale = np.abs(z0)
    scale[:n] = 1.0
    scale[2 * n : 3 * n] = 1.0
    W0, J = (np.array(v, dtype=float) for v in f(z0))
    J_fd = np.empty_like(J)
    for j in range(z0.size):
        h = 1e-5 * scale[j]
        e = np.zeros_like(z0)
        e[j] = h
        J_fd[:, j] = (np.array(f(z0 + e)[0]).ravel() - np.array(f(z0 - e)[0]).ravel()) / (2 * h)
    S, S_fd = J * scale, J_fd * scale  # d W / d (relative change)
    np.testing.assert_allclose(S_fd, S, rtol=1e-6, atol=1e-6 * np.abs(S).max())
    # structural facts: the steady state is independent of I; W_i is linear in its own load only
    np.testing.assert_array_equal(J[:, 4 * n + 1], 0.0)
    W0 = W0.ravel()
    load0 = z0[3 * n : 4 * n]
    np.testing.assert_allclose(J[:, 3 * n : 4 * n], np.diag(W0 / load0), rtol=1e-12, atol=0)


@pytest.mark.parametrize("kind, value", [("step_steer", 0.015), ("fixed_path", 50.0)])
def test_wear_derivative_wrt_speed_and_maneuver_value(kind, value):
    """The wear is also exactly differentiable in speed and in the step or radius (FD check)."""
    veh = light_commercial_vehicle()
    p = veh.params()
    V, val = ca.SX.sym("V"), ca.SX.sym("value")
    wear = model_function(2, kind)(p.x, p.cornering_stiffness, p.steer, p.load, p.mass, p.yaw_inertia, p.reference_load, V, val, 1.0, 1.0)[
        OUTPUTS.index("wear")
    ]
    q = ca.vertcat(V, val)
    f = ca.Function("f", [q], [wear, ca.jacobian(wear, q)])
    q0 = np.array([18.0, value])
    J = np.array(f(q0)[1])
    for j in range(2):
        h = 1e-5 * q0[j]
        e = np.zeros(2)
        e[j] = h
        fd = (np.array(f(q0 + e)[0]) - np.array(f(q0 - e)[0])).ravel() / (2 * h)
        np.testing.assert_allclose(fd, J[:, j], rtol=1e-6)
