"""The typed section of the turning-circle stage: results.json ``turning_circle`` (SI)."""
from __future__ import annotations

from dataclasses import dataclass

from optim.results import Section


@dataclass(frozen=True)
class EuCircleCheck(Section):
    """Council Directive 96/53/EC, Annex I, 1.5 (``models.turning.eu_circle_check``)."""

    outer_radius_limit: float  # m
    inner_radius_limit: float  # m
    wall_to_wall_radius_at_lock: float  # m
    inner_radius_at_12_5m: float | None  # m, on the circle of a 12.5 m outer radius; None where lock sweeps wider
    passes: bool
    reason: str


@dataclass(frozen=True)
class SweptPath(Section):
    """The swept width of a 90 deg turn whose guide follows an arc of ``radius``."""

    radius: float  # m
    turn_deg: float
    swept_width: float  # m, guided by the front outer body corner
    swept_width_steer_tyre_guided: float  # m, guided by the outer steer tyre (the PBS rules' guide)
    guide: str


@dataclass(frozen=True)
class TurningCircle(Section):
    """One design's turning circle at full lock, walking pace, its EU check and its swept path."""

    kerb_to_kerb_radius: float
    wall_to_wall_radius: float
    inner_radius: float
    steer_input: float  # rad, delta_ref at full lock
    beta: float  # rad
    turn_centre_x: float  # m, body frame from the CG
    turn_centre_y: float
    cg_path_radius: float  # m, the tightest CG path
    eu_96_53: EuCircleCheck
    swept_path: SweptPath


@dataclass(frozen=True)
class TurningCircleResult(TurningCircle):
    """results.json ``turning_circle`` (SI): the study's vehicle; ``optimum`` the same at the optimum."""

    basis: str
    optimum: TurningCircle | None = None
    OPTIONAL = ("optimum",)
