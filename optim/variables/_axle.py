"""The axle a per-axle kind acts on."""
from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from models.vehicle import Vehicle


def axle_index(vehicle: Vehicle, axle: str | None) -> int:
    """Index of ``axle`` on ``vehicle``; a kind with ``NEEDS_AXLE`` always has one (``check`` refuses a use without)."""
    if axle is None:
        raise ValueError("this design variable acts on one axle: give its axle")
    return vehicle.index(axle)
