"""Steady-state maneuver kinds, one module each, registered in ``KINDS``.

A kind (``ManeuverKind``) gives ``steady_state(p, speed, value) -> (delta, beta,
yaw_rate)`` at one speed and describes its own parameter ``value``: its name in
results (``PARAMETER``), its SI unit, the resolved maneuver's field holding it
(``FIELD``), the study key that gives it and that key's unit in SI
(``STUDY_KEY``, ``STUDY_SCALE``: degrees for a steering input), and how a
report names it (``describe``), and whether its speeds and parameter come from the
study's route stations (``STATIONS``: ``route``) or from ``maneuver.speeds_kmh`` and one
value (the others). Adding a kind means adding a module here and an entry in ``KINDS``.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from models._types import Expr, Scalar
from models.maneuvers import _fixed_path as fixed_path
from models.maneuvers import _route as route
from models.maneuvers import _step_steer as step_steer

if TYPE_CHECKING:
    from models.vehicle import VehicleParams

__all__ = ["KINDS", "ManeuverKind", "SPEED_KINDS"]


class ManeuverKind(Protocol):
    PARAMETER: str  # the parameter's name in results and sensitivity labels
    UNIT: str  # its SI unit
    FIELD: str  # the resolved maneuver's attribute holding it (SI)
    STUDY_KEY: str  # the study key giving it
    STUDY_SCALE: float  # SI value = STUDY_SCALE * study value
    COMPARISON: str  # what designs have in common under this kind
    STATIONS: bool  # speeds and parameter per speed from the route block, not maneuver.speeds_kmh

    def steady_state(self, p: VehicleParams, speed: Scalar, value: Scalar) -> tuple[Scalar, Expr, Expr]:
        """(steering input delta [rad], side slip beta [rad], yaw rate [rad/s]) at one speed."""

    def describe(self, value: Scalar) -> str:
        """The parameter in words with its unit, for reports (``value`` in SI)."""


KINDS: dict[str, ManeuverKind] = {"step_steer": step_steer, "fixed_path": fixed_path, "route": route}
SPEED_KINDS = tuple(k for k, m in KINDS.items() if not m.STATIONS)  # kinds a study's speeds_kmh can be compared under
