"""Tandem shift [m]: the rear axle group moves rearward by ``value`` as a unit.

The rear group is the axles behind the CG (``optim.variables._groups.rear_group``,
e.g. the rear tandem); each of them moves to x_i - value, so the group's spread
stays and the distance from the front axles to the group's centre grows by
``value``. The front axles do not move; the static loads are re-derived
(``GEOMETRIC``) by the load-sharing rule of ``models.vehicle.redistribute_loads``.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from optim.variables._groups import rear_group

if TYPE_CHECKING:
    from models.vehicle import Vehicle

UNIT = "m"
GEOMETRIC = True
NEEDS_AXLE = False
POSITIVE = False
MIN_AXLES = 3
AXLE_PARAMETER: str | None = None


def baseline(vehicle: Vehicle, axle: str | None = None) -> float:
    return 0.0


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None = None) -> None:
    for i in rear_group(vehicle):
        cols["x"][i] = cols["x"][i] - value
