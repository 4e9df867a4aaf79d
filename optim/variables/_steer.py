"""Steer gain s_i of one axle [-] (the steering relation delta_i / delta)."""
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
AXLE_PARAMETER: str | None = "steer"


def baseline(vehicle: Vehicle, axle: str | None) -> float:
    return vehicle.axles[axle_index(vehicle, axle)].steer


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None) -> None:
    cols["steer"][axle_index(vehicle, axle)] = value
