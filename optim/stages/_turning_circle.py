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

import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

from models.turning import PBS_RADIUS, eu_circle_check, geometry_of, swept_width_of, turning_circle_of
from optim.results import Section, StageResult

if TYPE_CHECKING:
    from models.vehicle import Vehicle
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

KEY = "turning_circle"
BLOCK = None  # no study block: it applies whenever the vehicle has a body and a lock
BASIS = ("walking pace (V -> 0): exact kinematics, the study's model (single or two track) and tyres for the turn "
         "centre (models.kinematics.walking_pace_state); wheel and body positions from track widths, twin spacing and "
         "the body block; inner road wheel at its lock (models.turning)")


def applies(study: Study) -> bool:
    return geometry_of(study.vehicle) is not None


def check(study: Study) -> list:
    return []


@dataclass(frozen=True)
class TurningCircleResult(Section):
    """results.json ``turning_circle`` (SI): the study's vehicle; ``optimum`` the same at the optimum."""

    kerb_to_kerb_radius: float
    wall_to_wall_radius: float
    inner_radius: float
    steer_input: float  # rad, delta_ref at full lock
    beta: float  # rad
    turn_centre_x: float  # m, body frame from the CG
    turn_centre_y: float
    cg_path_radius: float  # m, the tightest CG path
    eu_96_53: dict
    swept_path: dict
    basis: str
    optimum: dict | None = None
    extra: dict = field(default_factory=dict)
    OPTIONAL = ("optimum",)


SECTION = TurningCircleResult


def _of(vehicle: Vehicle) -> dict:
    circle = turning_circle_of(vehicle)
    # the stage applies only to a vehicle with a body and a lock (``applies``); a design changes neither
    assert circle is not None, "turning circle of a vehicle without a body or a steering lock"
    tc = asdict(circle)
    tc["eu_96_53"] = eu_circle_check(vehicle)
    tc["swept_path"] = {"radius": PBS_RADIUS, "turn_deg": 90.0,
                        "swept_width": swept_width_of(vehicle, "front_outer_corner"),
                        "swept_width_steer_tyre_guided": swept_width_of(vehicle, "outer_steer_tyre"),
                        "guide": "front outer body corner"}
    return tc


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    data = _of(study.vehicle)
    if core.optimum is not None:
        data["optimum"] = _of(core.optimum.vehicle)
    result = TurningCircleResult(**data, basis=BASIS)
    return StageResult(KEY, data=result, markdown=markdown(result, study.vehicle))


def _row(name: str, d: dict[str, Any]) -> str:
    eu = d["eu_96_53"]
    verdict = "passes" if eu["passes"] else "fails"
    return (f"| {name} | {d['kerb_to_kerb_radius']:.2f} | {d['wall_to_wall_radius']:.2f} | {d['inner_radius']:.2f} | "
            f"{d['swept_path']['swept_width']:.2f} | {d['swept_path']['swept_width_steer_tyre_guided']:.2f} | "
            f"{verdict}: {eu['reason']} |")


def markdown(r: TurningCircleResult, vehicle: Vehicle) -> str:
    locks = ", ".join(f"{a.name} {a.max_steer_deg:g} deg" for a in vehicle.axles if a.max_steer_deg is not None)
    b = vehicle.body
    assert b is not None, "the stage applies only to a vehicle with a body (applies)"
    rows = ["| design | kerb to kerb [m] | wall to wall [m] | inner [m] | swept width, 90 deg turn [m] "
            "| swept width, steer-tyre guided [m] | EU 96/53/EC (12.5 m / 5.3 m) |",
            "|---|---|---|---|---|---|---|", _row("study vehicle", asdict(r))]
    if r.optimum is not None:
        rows.append(_row("optimum", r.optimum))
    return "\n\n".join([
        "## Turning circle and low-speed swept path",
        f"At full lock of the inner road wheel (locks: {locks}) at walking pace; body {b.length:g} x {b.width:g} m, "
        f"{b.front_overhang:g} m ahead of the first axle. The turn centre lies {abs(r.turn_centre_x):.2f} m "
        f"{'behind' if r.turn_centre_x < 0 else 'ahead of'} the CG and {r.turn_centre_y:.2f} m to its side; the CG's "
        f"tightest path has a {r.cg_path_radius:.2f} m radius (steering input {math.degrees(r.steer_input):.2f} deg).",
        "\n".join(rows),
        f"Swept width: a 90 deg turn whose guide (the front outer body corner; or the outer steer tyre, as the "
        f"performance-based standards' low-speed swept path) follows a {PBS_RADIUS:g} m arc, the rear a no-slip "
        "tractrix (docs/vehicle-geometry.md). Basis: " + BASIS + ".",
    ])
