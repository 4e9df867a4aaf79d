"""Scale [-] on every axle's distance from the CG (1 = as given).

All axle positions scale about the CG, so every spacing (wheelbase, Ld, Lt)
scales and the CG keeps its relative place.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

if TYPE_CHECKING:
    from models.vehicle import Vehicle

UNIT = "-"
GEOMETRIC = True
NEEDS_AXLE = False
POSITIVE = True
MIN_AXLES = 2
AXLE_PARAMETER: str | None = None


def baseline(vehicle: Vehicle, axle: str | None = None) -> float:
    return 1.0


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None = None) -> None:
    cols["x"] = cols["x"] * value
