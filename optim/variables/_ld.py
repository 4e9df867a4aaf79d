"""Ld [m]: distance between the first two axles.

The first axle stays where it is (the front overhang is fixed by the body);
the second axle moves to x_2 = x_1 - Ld. When the second axle belongs to the
rear group (``optim.variables._groups.rear_group``: a 2-axle vehicle's rear
axle, or a 3-axle truck's rear tandem) the whole group moves with it, so a
tandem is never split; on a vehicle with two front axles only the second one
moves. The other axles do not move.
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
POSITIVE = True
MIN_AXLES = 2
AXLE_PARAMETER: str | None = None


def baseline(vehicle: Vehicle, axle: str | None = None) -> float:
    return vehicle.axles[0].x - vehicle.axles[1].x


def apply(cols: dict[str, ca.SX], value: float | ca.SX, vehicle: Vehicle, axle: str | None = None) -> None:
    group = rear_group(vehicle)
    moved = group if 1 in group else [1]
    shift = (cols["x"][0] - value) - cols["x"][1]  # how far the second axle moves (forward > 0)
    for i in moved:
        cols["x"][i] = cols["x"][i] + shift
