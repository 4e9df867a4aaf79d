"""Friction work per metre of each wheel of a two-axle car: lateral slip in bends, longitudinal slip
from traction and braking (quasi-static, at one point of a proving-ground lap).

At speed V [m/s], longitudinal acceleration a [m/s^2], path curvature kappa [1/m], bank
(crossfall) angle phi and grade angle theta [rad], for a car of mass m, wheelbase L, static front
load share f (so the CG lies (1 - f) L behind the front axle), CG height h and track T:

- lateral acceleration a_y = V^2 kappa; the tyres carry the part of it the bank does not,
  F_y = m (a_y cos phi - g sin phi), shared by the axles as in steady cornering (moment balance):
  F_y,front = f F_y, F_y,rear = (1 - f) F_y;
- the road's normal force N = m (g cos phi cos theta + a_y sin phi); axle loads N f - m a h / L and
  N (1 - f) + m a h / L (longitudinal load transfer); each axle's wheels F_z,i/2 +- F_y,i h / T
  (lateral load transfer in proportion to the axle's lateral force);
- the longitudinal force the tyres give, F_x = m (1 + r) a + 1/2 rho c_d A V^2 + c_rr N + m g sin theta
  (r the rotating-mass fraction): driven wheels alone when F_x > 0 (``drive_front``: front-wheel
  drive), the brakes shared front ``brake_front`` : rear when F_x < 0; each wheel by its load;
- lateral slip: both wheels of an axle at one slip angle alpha_i = F_y,i / (C_outer + C_inner), each
  wheel's stiffness C(F_z) of its tyre (the tyre file's small-slip stiffness at the wheel's load:
  linear in slip, valid while friction use stays small, up to about 4 m/s^2), wheel work C alpha^2;
- longitudinal slip: slip ratio s = F_x,w / (k_x F_z,w) with k_x the slip stiffness per unit load,
  wheel work F_x,w s = F_x,w^2 / (k_x F_z,w).

Rolling resistance and drag enter only as forces the driven wheels must give (their slip work);
the hysteresis loss of rolling is not friction in the contact and is not counted. Low-speed
scrub (the turning of the contact patch when steering at walking pace) is not modelled.
All arithmetic is casadi (exact derivatives); ``work_function`` maps it over many points.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import casadi as ca

from models._types import Expr, Scalar
from models.vehicle import GRAVITY

WHEELS = ("front_outer", "front_inner", "rear_outer", "rear_inner")


class WheelTyre(Protocol):
    """A tyre model as the car needs it (any ``models.tyres.TyreModel``)."""

    def cornering_stiffness(self, fz: Expr) -> Expr:
        """C(Fz) of one wheel [N/rad]."""
        ...


@dataclass(frozen=True)
class Car:
    mass: float  # kg
    wheelbase: float  # m
    front_share: float  # static front axle load / weight
    cg_height: float  # m
    track: float  # m
    tyre_front: WheelTyre | None  # None: no tyre given (no car to drive: point_work refuses it)
    tyre_rear: WheelTyre | None
    slip_stiffness_per_load: float  # k_x: longitudinal slip stiffness / wheel load [-]
    drag_area: float  # c_d A [m^2]
    air_density: float = 1.205  # kg/m^3
    rolling_resistance: float = 0.009  # c_rr [-]
    rotating_fraction: float = 0.14  # equivalent rotating mass / mass
    brake_front: float = 0.7  # front share of the braking force
    drive_front: bool = True


def point_work(car: Car, speed: Scalar, accel: Scalar, curvature: Scalar, bank: Scalar, grade: Scalar) -> dict[str, Expr]:
    """Per wheel (``WHEELS``), friction work per metre [J/m]: ``lateral`` and ``longitudinal`` (casadi), the latter
    also as ``traction`` (F_x > 0: acceleration, rolling resistance, drag, grade) and ``braking`` (F_x < 0)."""
    m, g, h, L, f = car.mass, GRAVITY, car.cg_height, car.wheelbase, car.front_share
    a_y = speed**2 * curvature
    f_y = m * (a_y * ca.cos(bank) - g * ca.sin(bank))
    normal = m * (g * ca.cos(bank) * ca.cos(grade) + a_y * ca.sin(bank))
    transfer = m * accel * h / L
    loads = (normal * f - transfer, normal * (1 - f) + transfer)
    lateral_axle = (f * f_y, (1 - f) * f_y)
    resist = 0.5 * car.air_density * car.drag_area * speed**2 + car.rolling_resistance * normal + m * g * ca.sin(grade)
    f_x = m * (1 + car.rotating_fraction) * accel + resist
    drive = (f_x, 0 * f_x) if car.drive_front else (0 * f_x, f_x)
    braking = (car.brake_front * f_x, (1 - car.brake_front) * f_x)
    long_axle = tuple(ca.if_else(f_x > 0, d, b) for d, b in zip(drive, braking))
    lateral, longitudinal = [], []
    for tyre, load, fy, fx in zip((car.tyre_front, car.tyre_rear), loads, lateral_axle, long_axle):
        assert tyre is not None, "the car needs a tyre on each axle"
        shift = fy * h / car.track
        wheels = (load / 2 + shift, load / 2 - shift)
        c = [tyre.cornering_stiffness(w) for w in wheels]
        alpha = fy / (c[0] + c[1])
        for w, cw in zip(wheels, c):
            lateral.append(cw * alpha**2)
            fxw = fx * w / load
            longitudinal.append(fxw**2 / (car.slip_stiffness_per_load * w))
    longitudinal = ca.vertcat(*longitudinal)
    return {"lateral": ca.vertcat(*lateral), "longitudinal": longitudinal,
            "traction": ca.if_else(f_x > 0, longitudinal, 0 * longitudinal),
            "braking": ca.if_else(f_x > 0, 0 * longitudinal, longitudinal)}


def work_function(car: Car) -> ca.Function:
    """casadi Function (speed, accel, curvature, bank, grade) -> (lateral, longitudinal, traction, braking), 4 wheels
    each [J/m]."""
    v, a, k, b, gr = (ca.SX.sym(n) for n in ("speed", "accel", "curvature", "bank", "grade"))
    out = point_work(car, v, a, k, b, gr)
    names = ["lateral", "longitudinal", "traction", "braking"]
    return ca.Function("wheel_work", [v, a, k, b, gr], [out[n] for n in names],
                       ["speed", "accel", "curvature", "bank", "grade"], names)
