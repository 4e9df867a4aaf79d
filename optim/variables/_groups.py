"""Axle groups: the axles behind the centre of gravity form the rear group (a tandem or a single axle).

Groups are taken from the vehicle as given (the study's positions), so a design
that moves axles never changes which axles belong together.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from models.vehicle import Vehicle


def rear_group(vehicle: Vehicle) -> list[int]:
    """Indices of the axles behind the CG (x < 0), front to rear."""
    return [i for i, a in enumerate(vehicle.axles) if a.x < 0]
