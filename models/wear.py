"""Friction-work wear indices (seed Eqs. 5, 9-11)."""
from __future__ import annotations

from models._types import Expr, Scalar


def wear_index(cornering_stiffness: Expr, alpha: Expr, load: Expr, reference_load: Scalar, abrasion: Scalar = 1.0,
               distance: Scalar = 1.0) -> Expr:
    """Lateral wear index per axle, seed Eq. 11 [N m, times Ab]::

        W_i = Ab * C_i * alpha_i^2 * S * F_N,i / F_N0

    ``C_i`` [N/rad], ``alpha_i`` [rad], ``S`` distance [m], ``F_N,i`` and
    ``F_N0`` [N], ``Ab`` abrasion coefficient (1 gives the friction work).
    Works elementwise on casadi or numpy arrays.
    """
    return abrasion * cornering_stiffness * alpha**2 * distance * load / reference_load


def longitudinal_friction_work(longitudinal_force: Expr, slip_ratio: Expr, distance: Scalar = 1.0) -> Expr:
    """Friction work of steady longitudinal driving or braking, seed Eq. 5 [N m]::

        L_a = F_x * beta_x * S

    ``F_x`` longitudinal tyre force [N], ``beta_x`` slip ratio
    (omega_w R - V)/V [-] (seed Eq. 3), ``S`` distance [m]. Force and slip have
    the same sign in driving and braking, so the work is non-negative.
    """
    return longitudinal_force * slip_ratio * distance


def friction_work_wear(lateral_force: Expr, alpha: Expr, load: Expr, reference_load: Scalar, abrasion: Scalar = 1.0,
                       distance: Scalar = 1.0) -> Expr:
    """Lateral wear index per axle for any tyre, the friction-work form of seed Eq. 11 [N m, times Ab]::

        W_i = Ab * S * (-F_i * alpha_i) * F_N,i / F_N0

    ``F_i`` the axle's lateral force [N] (TYDEX/ISO: opposite to alpha), so
    -F_i alpha_i >= 0; for F_i = -C_i alpha_i this is ``wear_index``.
    """
    return abrasion * distance * (-lateral_force * alpha) * load / reference_load
