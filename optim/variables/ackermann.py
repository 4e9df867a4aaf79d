"""Ackermann fraction of one steered axle [-] (two-track model): 0 parallel wheels, 1 full Ackermann."""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

if TYPE_CHECKING:
    from models.vehicle import Vehicle

UNIT = "-"
GEOMETRIC = False
NEEDS_AXLE = True
POSITIVE = False
MIN_AXLES = 2
AXLE_PARAMETER = None
COLUMN = "ackermann"  # the two-track column of models.vehicle.VehicleParams it sets


def baseline(vehicle: Vehicle, axle: str | None) -> float:
    return vehicle.axles[vehicle.index(axle)].ackermann


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None) -> None:
    cols["ackermann"][vehicle.index(axle)] = value
