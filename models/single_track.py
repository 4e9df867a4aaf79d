"""Linear single-track (bicycle) model of a vehicle with any number of axles.

States ``beta`` (vehicle side-slip angle [rad]) and ``yaw_rate`` omega [rad/s];
input the steering input ``delta`` [rad], axle i steering ``delta_i = s_i delta``.
Slip angle (seed Eq. 15, generalised)::

    alpha_i = beta + x_i * omega / V - delta_i        [rad]
    F_i     = -C_i * alpha_i                          [N]

Equations of motion (seed Eq. 12)::

    M V (beta' + omega) = sum F_i
    I omega'            = sum x_i F_i

With ``C0 = sum C_i``, ``C1 = sum C_i x_i``, ``C2 = sum C_i x_i^2``,
``D0 = sum C_i s_i``, ``D1 = sum C_i x_i s_i`` this is ``z' = A z + b delta``::

    A = [[-C0/(M V), -1 - C1/(M V^2)],
         [-C1/I,     -C2/(I V)      ]],   b = [D0/(M V), D1/I]

which for four axles at x = (a, b, -(c-Delta), -(c+Delta)) is exactly the
seed's Eq. 13; ``input_matrix`` gives the seed's per-axle B (Eq. 14).

All functions accept casadi SX/MX/DM (or floats for scalars) and return
casadi expressions: every output is exactly differentiable.
"""
from __future__ import annotations

import casadi as ca

from models._types import Expr, Scalar
from models.vehicle import GRAVITY, VehicleParams


def stiffness_moments(p: VehicleParams) -> tuple[Expr, Expr, Expr, Expr, Expr]:
    """(C0, C1, C2, D0, D1): sums of C_i, C_i x_i, C_i x_i^2, C_i s_i, C_i x_i s_i."""
    C, x, s = p.cornering_stiffness, p.x, p.steer
    return (
        ca.sum1(C),
        ca.sum1(C * x),
        ca.sum1(C * x**2),
        ca.sum1(C * s),
        ca.sum1(C * x * s),
    )


def state_matrix(p: VehicleParams, speed: Scalar) -> Expr:
    """A [2x2] of z = (beta, yaw_rate) at speed V [m/s] (seed Eq. 13)."""
    C0, C1, C2, _, _ = stiffness_moments(p)
    M, I, V = p.mass, p.yaw_inertia, speed
    return ca.vertcat(
        ca.horzcat(-C0 / (M * V), -1 - C1 / (M * V**2)),
        ca.horzcat(-C1 / I, -C2 / (I * V)),
    )


def input_matrix(p: VehicleParams, speed: Scalar) -> Expr:
    """B [2 x n_axles]: response to each axle's own steer angle delta_i (seed Eq. 14)."""
    C, x = p.cornering_stiffness, p.x
    return ca.vertcat((C / (p.mass * speed)).T, (C * x / p.yaw_inertia).T)


def steer_input_vector(p: VehicleParams, speed: Scalar) -> Expr:
    """b [2x1]: response to the steering input delta, b = B s."""
    return ca.mtimes(input_matrix(p, speed), p.steer)


def stability_margin(p: VehicleParams, speed: Scalar) -> Expr:
    """``C0 C2 - C1^2 - M V^2 C1`` [N^2 m^2/rad^2]: det(A) times M I V^2.

    The trace of A is always negative, so the steady state exists and is
    stable exactly when this is positive (V below the critical speed).
    """
    C0, C1, C2, _, _ = stiffness_moments(p)
    return C0 * C2 - C1**2 - p.mass * speed**2 * C1


def steady_state_step(p: VehicleParams, speed: Scalar, delta: Scalar) -> tuple[Expr, Expr]:
    """Steady state under a fixed steering input delta [rad]: (beta, yaw_rate).

    Solves A z + b delta = 0 in closed form (2x2 Cramer's rule).
    """
    C0, C1, C2, D0, D1 = stiffness_moments(p)
    M, V = p.mass, speed
    # C0 beta + (C1/V + M V) omega = D0 delta ;  C1 beta + (C2/V) omega = D1 delta
    det = C0 * C2 / V - C1 * (C1 / V + M * V)
    beta = delta * (D0 * C2 / V - D1 * (C1 / V + M * V)) / det
    yaw_rate = delta * (C0 * D1 - C1 * D0) / det
    return beta, yaw_rate


def steady_state_path(p: VehicleParams, speed: Scalar, radius: Scalar) -> tuple[Expr, Expr, Expr]:
    """Steady state on a path of radius R [m] at speed V: (delta, beta, yaw_rate).

    The yaw rate is V/R; the steering input and side slip follow from the two
    equilibrium equations.
    """
    C0, C1, C2, D0, D1 = stiffness_moments(p)
    M, V = p.mass, speed
    yaw_rate = V / radius
    # C0 beta - D0 delta = -(C1/V + M V) omega ;  C1 beta - D1 delta = -(C2/V) omega
    r1 = -(C1 / V + M * V) * yaw_rate
    r2 = -(C2 / V) * yaw_rate
    det = -C0 * D1 + C1 * D0
    beta = (-r1 * D1 + D0 * r2) / det
    delta = (C0 * r2 - C1 * r1) / det
    return delta, beta, yaw_rate


def slip_angles(p: VehicleParams, speed: Scalar, delta: Scalar, beta: Scalar, yaw_rate: Scalar) -> Expr:
    """alpha_i = beta + x_i omega / V - s_i delta [rad] (seed Eq. 15)."""
    return beta + p.x * yaw_rate / speed - p.steer * delta


def lateral_forces(p: VehicleParams, alpha: Expr) -> Expr:
    """F_i = -C_i alpha_i [N]."""
    return -p.cornering_stiffness * alpha


def crossfall_terms(crossfall: Scalar) -> tuple[Expr, Expr]:
    """(cos phi, sin phi) of a crossfall or grade given as a signed fraction (tan phi)."""
    return 1.0 / ca.sqrt(1.0 + crossfall**2), crossfall / ca.sqrt(1.0 + crossfall**2)


def curvature_steady_state(p: VehicleParams, curvature: Scalar, speed: Scalar, crossfall: Scalar = 0.0) -> tuple[Expr, Expr, Expr]:
    """(delta, beta, alpha) of the steady state on curvature kappa [1/m] at speed V [m/s] and crossfall c.

    ``curvature``, ``speed`` and ``crossfall`` are scalars or 1 x N rows of stations; delta and
    beta come back 1 x N, alpha n_axles x N. Equal to
    ``steady_state_path(p, V, 1/kappa)`` where that is defined (c = 0), and defined
    also at V = 0 and kappa = 0.
    """
    C0, C1, C2, D0, D1 = stiffness_moments(p)
    cos, sin = crossfall_terms(crossfall)
    r1 = -C1 * curvature - p.mass * (speed**2 * curvature * cos + GRAVITY * sin)
    r2 = -C2 * curvature
    det = C1 * D0 - C0 * D1
    beta = (-r1 * D1 + D0 * r2) / det
    delta = (C0 * r2 - C1 * r1) / det
    ones = ca.DM.ones(p.x.shape[0], 1)
    # column times row (casadi has no broadcasting): n_axles x N
    alpha = ca.mtimes(ones, beta) + ca.mtimes(p.x, curvature) - ca.mtimes(p.steer, delta)
    return delta, beta, alpha
