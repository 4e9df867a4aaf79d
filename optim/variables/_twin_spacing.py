"""Twin spacing of one axle on twin tyres [m] (two-track model): the distance between the twin's tyre centres."""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from optim.variables._axle import axle_index

if TYPE_CHECKING:
    from models.vehicle import Vehicle

UNIT = "m"
GEOMETRIC = False
NEEDS_AXLE = True
POSITIVE = True
MIN_AXLES = 2
AXLE_PARAMETER: str | None = None
COLUMN = "twin_spacing"  # the two-track column of models.vehicle.VehicleParams it sets


def baseline(vehicle: Vehicle, axle: str | None) -> float:
    return vehicle.axles[axle_index(vehicle, axle)].twin_spacing or 0.0


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None) -> None:
    cols["twin_spacing"][axle_index(vehicle, axle)] = value
