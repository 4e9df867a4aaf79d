"""The step responses of a ``transient:`` block and the checks of its claim's worst axle.

At each of the block's speeds the steering input steps to ``maneuver.steer_deg`` at t = 0
(``models.transient.step_response``, exact); the settled wear rate is the steady state's (exact), not
the last sample. The claim's ``expect.worst_axle`` is checked on the settled wear rate (the paper's
claim) and on the cumulative wear (the whole manoeuvre, transient included).
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from models.steady_state import outputs
from models.transient import settling_time, step_response
from optim.analyses.transient._sections import StepSeries, TransientCheck, TransientRun

if TYPE_CHECKING:
    from models.vehicle import Vehicle


def response_at(vehicle: Vehicle, speed: float, steer: float, time: np.ndarray, abrasion: float) -> TransientRun:
    """The step response at ``speed`` [m/s] to a step of ``steer`` [rad] on the grid ``time`` [s]."""
    r = step_response(vehicle, speed, steer, time, abrasion)
    # the settled rate from the steady-state solve (exact), not the last sample
    steady = outputs(vehicle.params(), "step_steer", steer, speed, abrasion, 1.0)
    settled = np.array(steady["wear"], float).ravel() * speed
    return TransientRun(
        speed=speed,
        settling_time=settling_time(vehicle, speed, 0.02),
        response=StepSeries(**r.to_dict()),
        settled_wear_power=settled.tolist(),
        peak_wear_power=r.wear_power.max(axis=0).tolist(),
        overshoot_percent=(100.0 * (r.wear_power.max(axis=0) / settled - 1.0)).tolist(),
        initial_wear_power=r.wear_power[0].tolist(),
        cumulative_wear=r.cumulative_wear[-1].tolist(),
        cumulative_wear_ratio_to_settled=(r.cumulative_wear[-1] / (settled * time[-1])).tolist(),
    )


def worst_axle_checks(runs: Sequence[TransientRun], names: Sequence[str], want: str) -> list[TransientCheck]:
    """Does ``want`` have the largest settled wear rate, and the largest cumulative wear, at every speed?"""
    checks = []
    for what, key, extra in (("settled wear rate", "settled_wear_power", ""),
                             ("cumulative wear", "cumulative_wear",
                              " (beyond the paper's claim: the whole manoeuvre, transient included)")):
        worst = [names[int(np.argmax(getattr(run, key)))] for run in runs]
        bad = [f"{run.speed * 3.6:g} km/h: {w}" for run, w in zip(runs, worst) if w != want]
        checks.append(TransientCheck(f"{want} has the largest {what} at every speed{extra}", not bad,
                                     "yes" if not bad else "no (" + ", ".join(bad) + ")"))
    return checks
