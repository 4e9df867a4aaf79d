"""Constraint metrics: handling quantities a study may bound (``design.constraints``), one module each.

A metric (``Metric``) declares its unit and whether it is taken at one speed
(``NEEDS_SPEED``: the constraint then needs ``speed_kmh``, and only then takes
one), and gives its value as a casadi expression of the vehicle. A metric of the
vehicle's low-speed geometry (``GEOMETRY``: turning circle, swept path) is also given
the geometry the design does not move (``models.turning.Geometry``: tracks, locks,
body). A metric of the roll model (``NEEDS_ROLL``) is given the study's vehicle, which must have
the static roll model. Adding a metric means adding a module and an entry in ``METRICS``; the
schema takes its names from here.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol

import casadi as ca

from optim.metrics import _equivalent_wheelbase as equivalent_wheelbase
from optim.metrics import _roll_stiffness_total as roll_stiffness_total
from optim.metrics import _srt as srt
from optim.metrics import _swept_width as swept_width
from optim.metrics import _turning_circle as turning_circle
from optim.metrics import _understeer_gradient as understeer_gradient
from optim.metrics import _yaw_rate_gain as yaw_rate_gain

if TYPE_CHECKING:
    from models.vehicle import Vehicle

__all__ = ["METRICS", "Metric", "check", "needs_geometry", "vehicle_problem"]


class Metric(Protocol):
    UNIT: str
    NEEDS_SPEED: bool

    # the metric of VehicleParams ``p`` (casadi), at ``speed`` [m/s] when NEEDS_SPEED; a GEOMETRY metric also
    # takes the low-speed geometry, a NEEDS_ROLL metric the study's vehicle: (p, speed, geometry or vehicle)
    value: Callable[..., ca.SX]


METRICS: dict[str, Metric] = {
    "understeer_gradient": understeer_gradient,
    "equivalent_wheelbase": equivalent_wheelbase,
    "yaw_rate_gain": yaw_rate_gain,
    "turning_circle": turning_circle,
    "swept_width": swept_width,
    "srt": srt,
    "roll_stiffness_total": roll_stiffness_total,
}


def needs_geometry(name: str) -> bool:
    return getattr(METRICS[name], "GEOMETRY", False)


def check(name: str, speed: float | None) -> str | None:
    """Why a constraint on metric ``name`` with ``speed`` (None: not given) is wrong, or None."""
    metric = METRICS[name]
    if metric.NEEDS_SPEED and speed is None:
        return f"{name} needs speed_kmh"
    if not metric.NEEDS_SPEED and speed is not None:
        return f"{name} is not taken at a speed: remove speed_kmh"
    return None


def vehicle_problem(name: str, vehicle: Vehicle) -> str | None:
    """Why metric ``name`` cannot be taken on ``vehicle`` (None: it can)."""
    if getattr(METRICS[name], "NEEDS_ROLL", False) and vehicle.roll_setup() is None:
        return (f"{name} needs the static roll model: give every axle roll_stiffness and roll_centre_height "
                "(vehicle.load_transfer: roll) and a cg_height > 0")
    return None
