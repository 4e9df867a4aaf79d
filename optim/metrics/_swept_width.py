"""Swept width [m] of the 90 deg low-speed turn whose front outer body corner follows a 12.5 m radius
(``models.turning.swept_path``, the performance-based standards' low-speed swept path). Needs the
vehicle's body and a lock (``GEOMETRY``)."""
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
    return turning.swept_path(p, cast("Geometry", geometry))["swept_width"]  # a geometry metric is given it
