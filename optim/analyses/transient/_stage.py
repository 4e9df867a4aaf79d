"""The transient stage: the step response of the seed's Fig. 2a and 5a (``optim.stages._transient`` registers it).

At each of the block's speeds (``optim.analyses.transient._spec.TransientSpec``) the steering input steps
to ``maneuver.steer_deg`` at t = 0 (``optim.analyses.transient._engine``, on ``models.transient``, exact);
the stage reports the side slip, yaw rate, each axle's friction power (wear rate) and its cumulative wear
over ``duration`` seconds, and checks the claim's ``expect.worst_axle`` on the settled wear rate and on
the cumulative wear.

For one vehicle the fair comparison (a step that settles on a given circle)
differs from the fixed input only by the size of the step: the model is
linear, so every response scales with delta and the wear with delta^2. The
shape and the ranking of the axles - all the claims of Fig. 2a/5a - are the
same under both, and the stage says so instead of plotting it twice.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

from models.handling import critical_speed_value
from optim.analyses.transient import _plots as plots
from optim.analyses.transient import _report as report
from optim.analyses.transient._engine import response_at, worst_axle_checks
from optim.analyses.transient._sections import TransientSection
from optim.analyses.transient._spec import TransientSpec
from optim.results import StageResult

if TYPE_CHECKING:
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

KEY = "transient"
BLOCK = TransientSpec
SECTION = TransientSection


def applies(study: Study) -> bool:
    return study.block(KEY) is not None


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    block: TransientSpec = study.block(KEY)
    veh, man = study.vehicle, study.maneuver
    steer = cast(float, man.steer)  # checked: a transient study gives steer_deg
    t = np.linspace(0.0, block.duration, block.points)
    runs = [response_at(veh, kmh / 3.6, steer, t, man.abrasion) for kmh in block.speeds_kmh]
    checks, holds = [], None
    if block.expect is not None and block.expect.worst_axle:
        checks = worst_axle_checks(runs, veh.axle_names, block.expect.worst_axle)
        holds = checks[0].holds  # the claim is the paper's: about the settled (steady-state) wear
    data = TransientSection(claim=block.claim, finding=block.finding, note=block.note, axles=veh.axle_names, steer=steer,
                            duration=float(t[-1]), runs=runs, checks=checks,
                            holds={"step_steer": holds, "fixed_path": holds} if holds is not None else {},
                            verdict=("holds" if holds else "does not hold") if holds is not None else "")
    text = report.markdown(data)
    if veh.tyre_setup().exact:  # the step response is the linear small-angle single-track model's
        text += report.exact_kinematics_note(veh.model)
    return StageResult(KEY, headline=True, data=data, markdown=text,
                       figures={"transient.png": plots.figure_of(data, study.name)})


def check(study: Study) -> list:
    """(dotted location, message) for every problem of the ``transient`` block."""
    vehicle, maneuver = study.vehicle, study.maneuver
    block = study.block(KEY)
    errors: list[tuple[tuple, str]] = []
    if maneuver.steer is None:
        errors.append((("transient",), "the step response needs maneuver.steer_deg (the step's size)"))
    if block.expect is not None:
        if block.expect.change is not None or block.expect.about_percent is not None:
            errors.append((("transient", "expect"), "a step response checks worst_axle only"))
        if block.expect.worst_axle and block.expect.worst_axle not in vehicle.axle_names:
            errors.append((("transient", "expect", "worst_axle"), f"no axle '{block.expect.worst_axle}' (axles: {', '.join(vehicle.axle_names)})"))
    v_crit = critical_speed_value(vehicle.params())
    for i, kmh in enumerate(block.speeds_kmh):
        if kmh / 3.6 >= v_crit:
            errors.append((("transient", "speeds_kmh", i), f"{kmh:g} km/h is at or above the critical speed {v_crit * 3.6:.1f} km/h"))
    return errors
