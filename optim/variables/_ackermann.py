"""Ackermann fraction of one steered axle [-] (two-track model): 0 parallel wheels, 1 full Ackermann."""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from optim.variables._axle import axle_index

if TYPE_CHECKING:
    from models.vehicle import Vehicle

UNIT = "-"
GEOMETRIC = False
NEEDS_AXLE = True
POSITIVE = False
MIN_AXLES = 2
AXLE_PARAMETER: str | None = None
COLUMN = "ackermann"  # the two-track column of models.vehicle.VehicleParams it sets


def baseline(vehicle: Vehicle, axle: str | None) -> float:
    return vehicle.axles[axle_index(vehicle, axle)].ackermann


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None) -> None:
    cols["ackermann"][axle_index(vehicle, axle)] = value
