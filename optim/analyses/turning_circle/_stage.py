"""The turning circle and the low-speed swept path of a vehicle with a body and a steering lock.

Applies to every study whose vehicle has both (``vehicle.body`` and an axle's ``max_steer_deg``;
the real-vehicle presets do). Reports, at the study's vehicle and at the optimum:

- ``turning_circle``: kerb-to-kerb, wall-to-wall and inner radius [m] at full lock, walking pace
  (``models.turning``), the turn centre and the steering input it rests on;
- ``eu_96_53``: Council Directive 96/53/EC, Annex I, 1.5 (a 12.5 m outer and 5.3 m inner swept
  circle), pass or fail;
- ``swept_path``: the swept width of the 90 deg turn on a 12.5 m radius guided by the front outer
  body corner, and the same guided by the outer steer tyre (the PBS rules' guide).
"""
from __future__ import annotations

from dataclasses import asdict
from typing import TYPE_CHECKING

from models.turning import PBS_RADIUS, eu_circle_check, geometry_of, swept_width_of, turning_circle_of
from optim.analyses.turning_circle._report import markdown
from optim.analyses.turning_circle._sections import EuCircleCheck, SweptPath, TurningCircle, TurningCircleResult
from optim.results import StageResult

if TYPE_CHECKING:
    from models.vehicle import Vehicle
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

KEY = "turning_circle"
BLOCK = None  # no study block: it applies whenever the vehicle has a body and a lock
SECTION = TurningCircleResult
BASIS = ("walking pace (V -> 0): exact kinematics, the study's model (single or two track) and tyres for the turn "
         "centre (models.kinematics.walking_pace_state); wheel and body positions from track widths, twin spacing and "
         "the body block; inner road wheel at its lock (models.turning)")


def applies(study: Study) -> bool:
    return geometry_of(study.vehicle) is not None


def check(study: Study) -> list:
    return []


def turning_circle(vehicle: Vehicle) -> TurningCircle:
    """The vehicle's turning circle, its EU check and its swept path (``models.turning``)."""
    circle = turning_circle_of(vehicle)
    eu = eu_circle_check(vehicle)
    # the stage applies only to a vehicle with a body and a lock (``applies``); a design changes neither
    assert circle is not None and eu is not None, "turning circle of a vehicle without a body or a steering lock"
    corner, tyre = swept_width_of(vehicle, "front_outer_corner"), swept_width_of(vehicle, "outer_steer_tyre")
    assert corner is not None and tyre is not None, "swept path of a vehicle without a body or a steering lock"
    swept = SweptPath(radius=PBS_RADIUS, turn_deg=90.0, swept_width=corner, swept_width_steer_tyre_guided=tyre,
                      guide="front outer body corner")
    return TurningCircle(**asdict(circle), eu_96_53=EuCircleCheck(**eu), swept_path=swept)


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    at = turning_circle(study.vehicle)
    optimum = turning_circle(core.optimum.vehicle) if core.optimum is not None else None
    result = TurningCircleResult(**{f: getattr(at, f) for f in at.__dataclass_fields__}, basis=BASIS, optimum=optimum)
    return StageResult(KEY, data=result, markdown=markdown(result, study.vehicle))
