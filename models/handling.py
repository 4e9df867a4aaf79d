"""Handling metrics of the N-axle single-track model (Winkler 1998; Gillespie 1992 ch. 6).

With the stiffness moments C0, C1, C2, D0, D1 (see ``single_track``)::

    yaw-rate gain        omega/delta = V / (L_eq + K V^2)          [1/s]
    equivalent wheelbase L_eq = (C0 C2 - C1^2) / (C0 D1 - C1 D0)    [m]
    understeer gradient  K = -M C1 / (C0 D1 - C1 D0)                [rad s^2/m]
    characteristic speed sqrt(L_eq/K)   (K/L_eq > 0: understeer)     [m/s]
    critical speed       sqrt((C0 C2 - C1^2)/(M C1))  (C1 > 0)       [m/s]

K is the steering input per lateral acceleration beyond the kinematic
L_eq/R: delta = L_eq/R + K a_y. For two axles K = (M/L)(b/C_f - a/C_r).
"""
from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import casadi as ca
import numpy as np

from models._types import Expr, Scalar
from models.single_track import state_matrix, stiffness_moments
from models.vehicle import VehicleParams


def equivalent_wheelbase(p: VehicleParams) -> Expr:
    C0, C1, C2, D0, D1 = stiffness_moments(p)
    return (C0 * C2 - C1**2) / (C0 * D1 - C1 * D0)


def understeer_gradient(p: VehicleParams) -> Expr:
    C0, C1, _, D0, D1 = stiffness_moments(p)
    return -p.mass * C1 / (C0 * D1 - C1 * D0)


def yaw_rate_gain(p: VehicleParams, speed: Scalar) -> Expr:
    """Steady-state yaw rate per steering input [1/s]."""
    return speed / (equivalent_wheelbase(p) + understeer_gradient(p) * speed**2)


def critical_speed_value(p: VehicleParams) -> float:
    """Numeric critical speed [m/s]; inf when the vehicle does not oversteer (C1 <= 0)."""
    C0, C1, C2, _, _ = (float(v) for v in stiffness_moments(p))
    mass = float(p.mass)
    if C1 <= 0:
        return float("inf")
    return float(np.sqrt((C0 * C2 - C1**2) / (mass * C1)))


def characteristic_speed_value(p: VehicleParams) -> float:
    """Numeric characteristic speed [m/s] (the yaw gain's size is largest there); inf unless the vehicle
    understeers. K and L_eq are per unit of the steering input, so a reversed steer gain turns both
    signs: the vehicle understeers when K / L_eq > 0, and |V / (L_eq + K V^2)| peaks at sqrt(L_eq / K)."""
    K, L = float(understeer_gradient(p)), float(equivalent_wheelbase(p))
    if L == 0 or not K / L > 0:
        return float("inf")
    return float(np.sqrt(L / K))


def eigenvalues(p: VehicleParams, speed: Scalar) -> np.ndarray:
    """Eigenvalues [1/s] of A at speed V (numeric, complex)."""
    return np.linalg.eigvals(np.array(ca.DM(state_matrix(p, speed))))


def _speed_or_none(v: float) -> float | None:
    return v if np.isfinite(v) else None


def handling_summary(p: VehicleParams, speeds: Iterable[float]) -> dict[str, Any]:
    """Numeric handling metrics of a vehicle, SI units, for reports and results.json.

    ``critical_speed`` is None (JSON null) when the vehicle does not oversteer:
    no speed makes it unstable. ``characteristic_speed`` is None unless it
    understeers (K / L_eq > 0): else the yaw-rate gain has no maximum.
    """
    eig = [eigenvalues(p, v) for v in speeds]
    return {
        "understeer_gradient": float(understeer_gradient(p)),
        "equivalent_wheelbase": float(equivalent_wheelbase(p)),
        "characteristic_speed": _speed_or_none(characteristic_speed_value(p)),
        "critical_speed": _speed_or_none(critical_speed_value(p)),
        "yaw_rate_gain": [float(yaw_rate_gain(p, v)) for v in speeds],
        "eigenvalues_real": [[float(e.real) for e in ev] for ev in eig],
        "eigenvalues_imag": [[float(e.imag) for e in ev] for ev in eig],
    }
