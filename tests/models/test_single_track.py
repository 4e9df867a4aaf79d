"""Single-track model matrices against the seed paper's equations, typed in by hand.

Seed paper (Cunha, da Silva & Costa Neto, DINAME 2007), four axles with the
symbols of its Fig. 1: a, b distances of axles 1 and 2 ahead of the CG, c the
distance of the tandem's centre behind it, Delta half the tandem spread, so
x = (a, b, -(c - Delta), -(c + Delta)).
"""
import casadi as ca
import numpy as np
import pytest

from models.single_track import (
    input_matrix,
    lateral_forces,
    slip_angles,
    stability_margin,
    state_matrix,
    steer_input_vector,
    stiffness_moments,
)
from models.vehicle import Axle, Vehicle, VehicleParams

# (M, I, a, b, c, Delta, C1, C2, C3, C4, V): a heavy bus-like case and an odd one.
SEED_CASES = [
    (26000.0, 3.0e5, 3.6325, 1.7025, 2.6675, 0.70, 3.66e5, 3.66e5, 3.86e5, 3.86e5, 20.8),
    (12000.0, 9.0e4, 2.9, 1.1, 3.4, 0.55, 2.1e5, 1.7e5, 2.6e5, 2.3e5, 7.0),
    (18000.0, 1.6e5, 4.1, 2.2, 1.9, 0.65, 3.0e5, 2.4e5, 4.2e5, 3.9e5, 33.0),
]


def four_axle(M, I, a, b, c, Delta, C1, C2, C3, C4, s=(1.0, 0.7, 0.0, 0.0)):
    x = (a, b, -(c - Delta), -(c + Delta))
    C = (C1, C2, C3, C4)
    axles = tuple(Axle(f"axle{i + 1}", x[i], C[i], 1.0e4, s[i]) for i in range(4))
    return Vehicle(mass=M, yaw_inertia=I, axles=axles)


def seed_eq13(M, I, a, b, c, Delta, C1, C2, C3, C4, V):
    """The seed's Eq. 13, as printed."""
    sum_c = C1 + C2 + C3 + C4
    first = a * C1 + b * C2 - (c - Delta) * C3 - (c + Delta) * C4
    second = a**2 * C1 + b**2 * C2 + (c - Delta) ** 2 * C3 + (c + Delta) ** 2 * C4
    return np.array(
        [
            [-sum_c / (M * V), -1.0 - first / (M * V**2)],
            [-first / I, -second / (I * V)],
        ]
    )


def seed_eq14(M, I, a, b, c, Delta, C1, C2, C3, C4, V):
    """The seed's Eq. 14, as printed (inputs delta_1, delta_2)."""
    return np.array([[C1 / (M * V), C2 / (M * V)], [a * C1 / I, b * C2 / I]])


def dm(expr):
    return np.array(ca.DM(expr), dtype=float)


@pytest.mark.parametrize("case", SEED_CASES)
def test_state_matrix_is_seed_eq13(case):
    """A of the N-axle model equals the paper's 4-axle Eq. 13."""
    *geometry, V = case
    p = four_axle(*geometry).params()
    np.testing.assert_allclose(dm(state_matrix(p, V)), seed_eq13(*case), rtol=1e-13)


@pytest.mark.parametrize("case", SEED_CASES)
def test_input_matrix_is_seed_eq14_plus_zero_columns_for_the_tandem(case):
    """B has the paper's Eq. 14 in the steered columns; the unsteered tandem's
    columns carry C_i/(M V) and x_i C_i / I (they act if the axle were steered)."""
    *geometry, V = case
    M, I, a, b, c, Delta, C1, C2, C3, C4 = geometry
    B = dm(input_matrix(four_axle(*geometry).params(), V))
    assert B.shape == (2, 4)
    np.testing.assert_allclose(B[:, :2], seed_eq14(*case), rtol=1e-13)
    tandem = np.array(
        [[C3 / (M * V), C4 / (M * V)], [-(c - Delta) * C3 / I, -(c + Delta) * C4 / I]]
    )
    np.testing.assert_allclose(B[:, 2:], tandem, rtol=1e-13)


@pytest.mark.parametrize("case", SEED_CASES)
def test_steer_input_vector_is_seed_B_times_steer_relation(case):
    """b = B [1, s_2]^T: delta_1 = delta, delta_2 = s_2 delta (seed Eq. 12)."""
    *geometry, V = case
    s2 = 0.7
    b = dm(steer_input_vector(four_axle(*geometry, s=(1.0, s2, 0.0, 0.0)).params(), V))
    np.testing.assert_allclose(b.ravel(), seed_eq14(*case) @ np.array([1.0, s2]), rtol=1e-13)


def test_state_matrix_of_two_axles_is_textbook_bicycle():
    """Two axles (Gillespie 1992): A = [[-(Cf+Cr)/(mV), -1-(a Cf - b Cr)/(mV^2)],
    [-(a Cf - b Cr)/I, -(a^2 Cf + b^2 Cr)/(I V)]]."""
    m, I, a, b, Cf, Cr, V = 1500.0, 2500.0, 1.1, 1.5, 8.0e4, 9.0e4, 25.0
    veh = Vehicle(m, I, (Axle("f", a, Cf, 8000.0, 1.0), Axle("r", -b, Cr, 6700.0, 0.0)))
    expected = np.array(
        [
            [-(Cf + Cr) / (m * V), -1 - (a * Cf - b * Cr) / (m * V**2)],
            [-(a * Cf - b * Cr) / I, -(a**2 * Cf + b**2 * Cr) / (I * V)],
        ]
    )
    np.testing.assert_allclose(dm(state_matrix(veh.params(), V)), expected, rtol=1e-13)


def test_stiffness_moments_by_hand():
    """C0 = sum C, C1 = sum C x, C2 = sum C x^2, D0 = sum C s, D1 = sum C x s."""
    veh = Vehicle(
        1000.0,
        1000.0,
        (Axle("1", 2.0, 10.0, 1.0, 1.0), Axle("2", 1.0, 20.0, 1.0, 0.5), Axle("3", -3.0, 30.0, 1.0, 0.0)),
    )
    # C0 = 60; C1 = 20 + 20 - 90 = -50; C2 = 40 + 20 + 270 = 330; D0 = 10 + 10 = 20; D1 = 20 + 10 = 30
    got = [float(v) for v in stiffness_moments(veh.params())]
    assert got == pytest.approx([60.0, -50.0, 330.0, 20.0, 30.0], rel=1e-15)


def test_slip_angles_are_seed_eq15():
    """alpha_1 = beta + a w/V - delta_1, alpha_2 = beta + b w/V - delta_2,
    alpha_3 = beta - (c - Delta) w/V, alpha_4 = beta - (c + Delta) w/V."""
    a, b, c, Delta = 3.0, 1.2, 2.5, 0.6
    beta, w, V, delta, s2 = -0.004, 0.15, 12.0, 0.03, 0.7
    p = four_axle(2e4, 2e5, a, b, c, Delta, 1.0, 1.0, 1.0, 1.0, s=(1.0, s2, 0.0, 0.0)).params()
    expected = [
        beta + a * w / V - delta,
        beta + b * w / V - s2 * delta,
        beta - (c - Delta) * w / V,
        beta - (c + Delta) * w / V,
    ]
    np.testing.assert_allclose(dm(slip_angles(p, V, delta, beta, w)).ravel(), expected, rtol=1e-14)


def test_lateral_force_opposes_slip_angle():
    """F_i = -C_i alpha_i (a positive slip angle gives a negative force)."""
    p = four_axle(2e4, 2e5, 3.0, 1.2, 2.5, 0.6, 1e5, 2e5, 3e5, 4e5).params()
    alpha = ca.DM([0.01, -0.02, 0.0, 0.005])
    np.testing.assert_allclose(dm(lateral_forces(p, alpha)).ravel(), [-1000.0, 4000.0, 0.0, -2000.0])


@pytest.mark.parametrize("case", SEED_CASES)
def test_stability_margin_is_det_of_seed_A_times_M_I_V2(case):
    """stability_margin = det(A) * M I V^2 with A from Eq. 13."""
    *geometry, V = case
    M, I = geometry[0], geometry[1]
    p = four_axle(*geometry).params()
    expected = np.linalg.det(seed_eq13(*case)) * M * I * V**2
    assert float(stability_margin(p, V)) == pytest.approx(expected, rel=1e-9)


def test_matrices_accept_casadi_symbols():
    """A built from SX symbols evaluates to the numeric A (the model is symbolic end to end)."""
    case = SEED_CASES[1]
    *geometry, V = case
    num = four_axle(*geometry).params()
    sym = {k: ca.SX.sym(k, 4) for k in ("x", "cornering_stiffness", "steer", "load")}
    sym.update({k: ca.SX.sym(k) for k in ("mass", "yaw_inertia", "reference_load")})
    A_sym = state_matrix(VehicleParams(**sym), V)
    f = ca.Function("A", list(sym.values()), [A_sym])
    A_val = f(*[getattr(num, k) for k in sym])
    np.testing.assert_allclose(dm(A_val), seed_eq13(*case), rtol=1e-13)
