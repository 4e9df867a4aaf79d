"""Kinematics of the steady state: the small-angle model and the exact one (see docs/kinematics.md).

A wheel station at (x, y) of the vehicle (x ahead of the CG, y to the left), steered by its
road-wheel angle delta, on a vehicle whose CG moves at speed V with side slip beta and yaw rate
omega, has the velocity (u - y omega, v + x omega), u = V cos(beta), v = V sin(beta), so its slip
angle is::

    alpha = atan2(v + x omega, u - y omega) - delta                     (exact)
          = atan2(sin(beta) + x kappa, cos(beta) - y kappa) - delta     (divided by V, kappa = omega / V)
    alpha = beta + x kappa - delta                                      (small_angle: the seed's Eq. 15)

Written with the path curvature kappa of the CG, nothing divides by V: at V = 0 the slip angles
are the geometry's alone, and a station at walking pace or standstill is solved in that limit.

Force and moment balance in vehicle axes, exact. The tyre's lateral force F (wheel axes,
TYDEX/ISO) and its longitudinal force X (traction, wheel axes) act on the vehicle through the
wheel angle: (X cos(delta) - F sin(delta), X sin(delta) + F cos(delta)). The steady turn's
acceleration a_y = V^2 kappa points at the turn centre, perpendicular to the velocity, so in
vehicle axes it is a_y (-sin(beta), cos(beta))::

    sum X cos(delta) - F sin(delta) = -M a_y sin(beta)                  (longitudinal)
    sum X sin(delta) + F cos(delta) =  M a_y cos(beta)                  (lateral)
    sum x (X sin(delta) + F cos(delta)) - y (X cos(delta) - F sin(delta)) = 0   (yaw)

The longitudinal components -F sin(delta) of the steered wheels' lateral forces hold the vehicle
back in a turn: the drive axles' traction X_i = d_i T (``drive_split`` d) carries them. The first
equation gives T explicitly, so the unknowns stay (beta, delta) as in the small-angle model, whose
equations (sum F = M a_y, sum x F = 0, X = 0) are the limit of these at small angles. The
traction slips its tyres: its friction work per metre is X_i^2 / C_x,i (the longitudinal slip
stiffness C_x,i = ``LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD`` F_N,i, the route block's default).

Every function takes casadi expressions and returns casadi expressions: exact derivatives.
"""
from __future__ import annotations

import casadi as ca

from models.vehicle import GRAVITY

KINEMATICS = ("small_angle", "exact")
MODELS = ("single_track", "two_track")
LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD = 17.7  # C_x / F_N [-]: the route block's default slip stiffness


def wheel_slip_angle(x, y, delta, beta, kappa):
    """Exact slip angle [rad] of a wheel at (x, y) with road-wheel angle delta, CG side slip beta,
    path curvature kappa [1/m] (``omega / V``): ``atan2(sin(beta) + x kappa, cos(beta) - y kappa) - delta``."""
    return ca.atan2(ca.sin(beta) + x * kappa, ca.cos(beta) - y * kappa) - delta


def slip_angles(p, beta, delta, kappa, kinematics: str = "exact"):
    """Per-axle slip angles of the single-track model (every axle at y = 0) [rad]."""
    if kinematics == "exact":
        return wheel_slip_angle(p.x, 0.0, p.steer * delta, beta, kappa)
    return beta + p.x * kappa - p.steer * delta


def drive_vector(setup, n: int):
    """The traction's share per axle as a casadi column (the setup's, else the last axle alone)."""
    split = setup.drive_split if setup.drive_split is not None else (0.0,) * (n - 1) + (1.0,)
    return ca.DM(split)


def exact_balance(p, beta, delta, kappa, a_y, drive, forces):
    """The exact single-track equilibrium at (beta, delta) on curvature kappa at lateral acceleration a_y.

    ``forces(alpha)`` gives the axles' lateral forces [N] (tyre model and load transfer), ``drive``
    the traction's split per axle. Returns ``(r, alpha, F, X)``: the residual of the lateral and yaw
    balance relative to M g (and M g times 1 m), the slip angles, lateral forces and the traction per
    axle [N] that the longitudinal balance asks for.
    """
    alpha = slip_angles(p, beta, delta, kappa, "exact")
    F = forces(alpha)
    wheel = p.steer * delta
    c, s = ca.cos(wheel), ca.sin(wheel)
    traction = (ca.sum1(F * s) - p.mass * a_y * ca.sin(beta)) / ca.sum1(drive * c)
    X = drive * traction
    lateral = X * s + F * c
    weight = p.mass * GRAVITY
    r = ca.vertcat((ca.sum1(lateral) - p.mass * a_y * ca.cos(beta)) / weight, ca.sum1(p.x * lateral) / weight)
    return r, alpha, F, X


def traction_work(X, load, distance=1.0):
    """Friction work of the traction X [N] per axle over ``distance`` [m]: X^2 / (C_x/F_N * F_N) * S (Eq. 5)."""
    return X**2 / (LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD * load) * distance


def ackermann_angle(delta_c, y, arm, fraction):
    """Road-wheel angle [rad] of a wheel at lateral position y [m] for the virtual centre-wheel angle
    delta_c, its axle ``arm`` [m] ahead of the Ackermann reference line: full Ackermann
    ``tan(delta_w) = tan(delta_c) / (1 - y tan(delta_c) / arm)``, blended with the parallel wheel
    (delta_c) linearly in angle by ``fraction`` in [0, 1]."""
    t = ca.tan(delta_c)
    full = ca.atan2(t, 1 - y * t / arm)
    return delta_c + fraction * (full - delta_c)
