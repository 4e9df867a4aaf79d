"""Wall-to-wall turning-circle radius [m] at full lock, walking pace (``models.turning.turning_circle``).

The outer radius of the circle the body sweeps: Directive 96/53/EC asks at most 12.5 m
(``max: 12.5`` in a study's constraints). Needs the vehicle's body and a lock (``GEOMETRY``).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, cast

import casadi as ca

from models import turning

if TYPE_CHECKING:

    from models.turning import Geometry
    from models.vehicle import VehicleParams

UNIT = "m"
NEEDS_SPEED = False
GEOMETRY = True


def value(p: VehicleParams, speed: float | None = None, geometry: Geometry | None = None) -> ca.SX:
    return turning.turning_circle(p, cast("Geometry", geometry))["wall_to_wall_radius"]  # a geometry metric is given it
