"""Exact step response of the linear single-track model (the seed's Fig. 2a and 5a).

At t = 0 the steering input jumps from 0 to ``delta`` [rad] and stays there;
the vehicle starts straight (z(0) = 0). With ``A``, ``b`` from
``models.single_track`` (``state_matrix``, ``steer_input_vector``)::

    z' = A z + b delta,  z = (beta, yaw_rate)
    z(t) = A^-1 (e^{At} - I) b delta  =  [e^{M t}]_{0:2, 2} delta,
    M = [[A, b], [0, 0]]                (augmented matrix; no inverse needed)

so the response is exact at every time of the grid (matrix exponential,
``scipy.linalg.expm``), not integrated. From z(t), seed Eq. 15 gives the
slip angles and ``F_i = -C_i alpha_i`` the lateral forces.

Wear during the transient (seed Eq. 11 with dS = V dt)::

    wear_power_i(t)    = Ab C_i alpha_i(t)^2 V F_N,i / F_N0            [N m/s = W]
                         (friction power of axle i, load-weighted)
    wear_per_metre_i(t)= wear_power_i / V                              [N m/m]
                         (equals the steady-state wear index at S = 1 m once settled)
    cumulative_wear_i(t) = integral_0^t wear_power_i dt                [N m]

The cumulative wear is exact too. With the steady state z_ss = -A^-1 b delta
and the decaying part e(t) = z - z_ss = e^{At} e0 (e0 = -z_ss), each slip
angle is alpha_i = alpha_ss,i + h_i . e with h_i = (1, x_i/V), so::

    int_0^t alpha_i^2 = alpha_ss,i^2 t + 2 alpha_ss,i h_i . int e + h_i^T P h_i
    int_0^t e dt      = A^-1 (e(t) - e0)
    P = int_0^t e e^T dt  solves  A P + P A^T = e(t) e(t)^T - e0 e0^T  (Lyapunov)

which is well conditioned at any t for a stable A (below the critical speed).

Numbers in, numpy arrays out; no casadi symbols leave this module.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from models.single_track import state_matrix, steer_input_vector
from models.vehicle import Vehicle


@dataclass
class StepResponse:
    """Step response on a time grid (SI units; per-axle arrays are n_times x n_axles)."""

    time: np.ndarray  # s
    speed: float  # m/s
    steer: float  # rad, the steering input delta after the step
    beta: np.ndarray  # rad
    yaw_rate: np.ndarray  # rad/s
    lateral_acceleration: np.ndarray  # m/s^2, V (beta' + omega)
    slip_angles: np.ndarray  # rad
    lateral_forces: np.ndarray  # N
    wear_power: np.ndarray  # N m/s (times Ab)
    wear_per_metre: np.ndarray  # N m/m (times Ab)
    cumulative_wear: np.ndarray  # N m (times Ab)

    def to_dict(self) -> dict:
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in self.__dict__.items()}


def system(vehicle: Vehicle, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Numeric ``(A [2x2], b [2])`` of the vehicle at speed V [m/s]."""
    p = vehicle.params()
    A = np.array(ca.DM(state_matrix(p, speed)), float)
    b = np.array(ca.DM(steer_input_vector(p, speed)), float).ravel()
    return A, b


def augmented_matrix(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """M = [[A, b], [0, 0]] [1/s]: the constant steering input as a third state."""
    M = np.zeros((3, 3))
    M[:2, :2] = A
    M[:2, 2] = b
    return M


def axle_rows(vehicle: Vehicle, speed: float) -> np.ndarray:
    """g_i = (1, x_i/V, -s_i): alpha_i = g_i . (beta, yaw_rate, delta) [n_axles x 3]."""
    return np.array([[1.0, a.x / speed, -a.steer] for a in vehicle.axles])


def step_response(vehicle: Vehicle, speed: float, delta: float, time: ArrayLike, abrasion: float = 1.0) -> StepResponse:
    """Response to a step of the steering input to ``delta`` [rad] at t = 0, at speed V [m/s].

    ``time`` [s]: grid of non-negative times (any spacing). See the module
    docstring for the equations; every output is exact on the grid.
    """
    t = np.asarray(time, float)
    if np.any(t < 0):
        raise ValueError("times must be non-negative")
    A, b = system(vehicle, speed)
    M = augmented_matrix(A, b)
    xi0 = np.array([0.0, 0.0, delta])
    from scipy.linalg import expm  # lazy: scipy.linalg costs 0.19 s at start-up

    xi = np.array([expm(M * tk) @ xi0 for tk in t])  # n_times x 3
    beta, yaw = xi[:, 0], xi[:, 1]
    g = axle_rows(vehicle, speed)
    alpha = xi @ g.T
    C = np.array([a.cornering_stiffness for a in vehicle.axles])
    load_ratio = np.array([a.load for a in vehicle.axles]) / vehicle.resolved_reference_load
    weight = abrasion * C * load_ratio  # N/rad
    power = weight * alpha**2 * speed
    cumulative = weight * speed * _integral_alpha_squared(A, b, delta, g, t)
    zdot = xi[:, :2] @ A.T + np.outer(np.ones(len(t)), b) * delta
    return StepResponse(
        time=t,
        speed=float(speed),
        steer=float(delta),
        beta=beta,
        yaw_rate=yaw,
        lateral_acceleration=speed * (zdot[:, 0] + yaw),
        slip_angles=alpha,
        lateral_forces=-C * alpha,
        wear_power=power,
        wear_per_metre=power / speed,
        cumulative_wear=cumulative,
    )


def _integral_alpha_squared(A: np.ndarray, b: np.ndarray, delta: float, g: np.ndarray, t: np.ndarray) -> np.ndarray:
    """int_0^t alpha_i^2 dt [rad^2 s] at each time (n_times x n_axles), exact (module docstring)."""
    from scipy.linalg import expm, solve_continuous_lyapunov  # lazy: scipy.linalg costs 0.19 s at start-up

    z_ss = -np.linalg.solve(A, b * delta)
    e0 = -z_ss
    h = g[:, :2]
    alpha_ss = g @ np.append(z_ss, delta)
    out = np.empty((len(t), len(g)))
    for k, tk in enumerate(t):
        e = expm(A * tk) @ e0
        int_e = np.linalg.solve(A, e - e0)
        P = solve_continuous_lyapunov(A, np.outer(e, e) - np.outer(e0, e0))
        out[k] = alpha_ss**2 * tk + 2 * alpha_ss * (h @ int_e) + np.einsum("ij,jk,ik->i", h, P, h)
    return out


def settling_time(vehicle: Vehicle, speed: float, fraction: float = 1e-3) -> float:
    """Time [s] for the slowest mode to decay to ``fraction`` of its start: ln(1/fraction)/min|Re(lambda)|."""
    A, _ = system(vehicle, speed)
    rate = float(np.min(-np.linalg.eigvals(A).real))
    if rate <= 0:
        return float("inf")
    return float(np.log(1.0 / fraction) / rate)
