"""CG shift [m]: the centre of gravity moves forward by ``value`` against the axles.

Every axle position changes to x_i - value (x is measured from the CG), so
the wheelbase and all spacings stay; the static loads are re-derived
(``GEOMETRIC``): for two axles exactly by statics, the front axle taking a
larger share when value > 0. Cornering stiffnesses are not changed.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

if TYPE_CHECKING:
    from models.vehicle import Vehicle

UNIT = "m"
GEOMETRIC = True
NEEDS_AXLE = False
POSITIVE = False
MIN_AXLES = 2
AXLE_PARAMETER: str | None = None


def baseline(vehicle: Vehicle, axle: str | None = None) -> float:
    return 0.0


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None = None) -> None:
    cols["x"] = cols["x"] - value
