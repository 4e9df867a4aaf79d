"""The axles' total roll stiffness sum K_i [N m/rad] (``models.roll``): with ``min`` = ``max`` it holds
the total while ``roll_stiffness`` variables move it between axles (anti-roll bars trading stiffness).
Needs the static roll model."""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from models.roll import stiffness_of
from optim.metrics._roll import roll_of

if TYPE_CHECKING:
    from models.vehicle import Vehicle, VehicleParams

UNIT = "N m/rad"
NEEDS_SPEED = False
NEEDS_ROLL = True  # only on a vehicle with the static roll model


def value(p: VehicleParams, speed: float | None = None, vehicle: Vehicle | None = None) -> ca.SX:
    return ca.sum1(stiffness_of(roll_of(vehicle), p.roll_stiffness))
