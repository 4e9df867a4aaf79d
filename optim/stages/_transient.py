"""``transient:`` block - the step response of the seed's Fig. 2a and 5a.

At each of the block's speeds the steering input steps to
``maneuver.steer_deg`` at t = 0 (``models.transient.step_response``, exact);
the stage reports the side slip, yaw rate, each axle's friction power (wear
rate) and its cumulative wear over ``duration`` seconds, and checks the
claim's ``expect.worst_axle`` on the settled wear rate and on the cumulative
wear.

For one vehicle the fair comparison (a step that settles on a given circle)
differs from the fixed input only by the size of the step: the model is
linear, so every response scales with delta and the wear with delta^2. The
shape and the ranking of the axles - all the claims of Fig. 2a/5a - are the
same under both, and the stage says so instead of plotting it twice.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, cast

import numpy as np
from pydantic import Field

from models.handling import critical_speed_value
from models.steady_state import outputs
from models.transient import settling_time, step_response
from optim._figures import figure
from optim._mdtext import md_text
from optim._plots import COLOURS, plt, to_png
from optim.analyses.variants._spec import ExpectSpec
from optim.results import Section, StageResult
from optim.schema import Real, Strict, Text


class TransientSpec(Strict):
    """Step response (seed Fig. 2a/5a) at some speeds, with cumulative wear."""

    speeds_kmh: Annotated[list[Real("speed_kmh")], Field(min_length=1, max_length=6)]
    duration: Real("duration") = 3.0  # s
    points: Annotated[int, Field(ge=11, le=5001)] = 301
    claim: Text = ""
    finding: Text = ""
    note: Text = ""
    expect: ExpectSpec | None = None  # worst_axle only: in settled wear rate and in cumulative wear


if TYPE_CHECKING:
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

KEY = "transient"
BLOCK = TransientSpec
STYLES = ["-", "--", ":", "-."]


def applies(study: Study) -> bool:
    return study.block(KEY) is not None


@dataclass(frozen=True)
class TransientRun(Section):
    """The step response at one speed [m/s]; per-axle lists: wear power [N m/s], wear [N m]."""

    speed: float
    settling_time: float  # s, 2 %
    response: dict  # models.transient.StepResponse.to_dict(): time series
    settled_wear_power: list  # the steady state's (exact), not the last sample
    peak_wear_power: list
    overshoot_percent: list
    initial_wear_power: list
    cumulative_wear: list
    cumulative_wear_ratio_to_settled: list  # against what the settled rate over the whole time would say


@dataclass(frozen=True)
class TransientCheck(Section):
    check: str
    holds: bool
    value: str


@dataclass(frozen=True)
class TransientSection(Section):
    """results.json ``transient``: step responses at the block's speeds and the claim's checks."""

    claim: str | None
    finding: str | None
    note: str | None
    axles: list  # names
    steer: float  # rad, the step
    duration: float  # s
    runs: list[TransientRun]
    checks: list[TransientCheck]
    holds: dict  # comparison -> holds (empty without a claim to check)
    verdict: str


SECTION = TransientSection


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    block: TransientSpec = study.block(KEY)
    veh, man = study.vehicle, study.maneuver
    names = veh.axle_names
    t = np.linspace(0.0, block.duration, block.points)
    runs = []
    for kmh in block.speeds_kmh:
        V = kmh / 3.6
        r = step_response(veh, V, cast(float, man.steer), t, man.abrasion)  # checked: a transient study gives steer_deg

        # the settled rate from the steady-state solve (exact), not the last sample
        steady = outputs(veh.params(), "step_steer", man.steer, V, man.abrasion, 1.0)
        settled = np.array(steady["wear"], float).ravel() * V
        runs.append(TransientRun(
            speed=V,
            settling_time=settling_time(veh, V, 0.02),
            response=r.to_dict(),
            settled_wear_power=settled.tolist(),
            peak_wear_power=r.wear_power.max(axis=0).tolist(),
            overshoot_percent=(100.0 * (r.wear_power.max(axis=0) / settled - 1.0)).tolist(),
            initial_wear_power=r.wear_power[0].tolist(),
            cumulative_wear=r.cumulative_wear[-1].tolist(),
            cumulative_wear_ratio_to_settled=(r.cumulative_wear[-1] / (settled * t[-1])).tolist(),
        ))
    checks, holds = [], None
    if block.expect is not None and block.expect.worst_axle:
        want = block.expect.worst_axle
        for what, key, extra in (("settled wear rate", "settled_wear_power", ""),
                                 ("cumulative wear", "cumulative_wear",
                                  " (beyond the paper's claim: the whole manoeuvre, transient included)")):
            worst = [names[int(np.argmax(getattr(run, key)))] for run in runs]
            bad = [f"{run.speed * 3.6:g} km/h: {w}" for run, w in zip(runs, worst) if w != want]
            checks.append(TransientCheck(f"{want} has the largest {what} at every speed{extra}", not bad,
                                         "yes" if not bad else "no (" + ", ".join(bad) + ")"))
        holds = checks[0].holds  # the claim is the paper's: about the settled (steady-state) wear
    data = TransientSection(claim=block.claim, finding=block.finding, note=block.note, axles=names, steer=cast(float, man.steer),
                            duration=float(t[-1]), runs=runs, checks=checks,
                            holds={"step_steer": holds, "fixed_path": holds} if holds is not None else {},
                            verdict=("holds" if holds else "does not hold") if holds is not None else "")
    text = markdown(data)
    if study.vehicle.tyre_setup().exact:  # the step response is the linear small-angle single-track model's
        text += ("\n\nThe step response is the linear single-track model's on the small-angle kinematics; the study's "
                 f"steady states are on the exact kinematics ({study.vehicle.model}; docs/kinematics.md).")
    return StageResult(KEY, headline=True, data=data, markdown=text, figures={"transient.png": figure_of(data, study.name)})


def markdown(data: TransientSection) -> str:
    names = data.axles
    title = f"## {md_text(data.finding)}: step response" if data.finding else "## Step response"
    parts = [title]
    if data.claim:
        parts.append(f"**Claim.** {md_text(data.claim)}")
    if data.verdict:
        parts.append(f"**Verdict: {data.verdict}** (under both comparisons: for one vehicle a step that settles on "
                     "a given circle is the fixed step scaled, and the linear model's responses scale with it, the "
                     "wear with its square; shapes and the ranking of the axles do not change).")
    if data.note:
        parts.append(f"**Physics.** {md_text(data.note)}")
    if data.checks:
        parts.append("\n".join(f"- {c.check}: **{'holds' if c.holds else 'fails'}** ({c.value})" for c in data.checks))
    why = []
    for run in data.runs:
        kmh = run.speed * 3.6
        jumps = [(n, i0 / s0) for n, i0, s0 in zip(names, run.initial_wear_power, run.settled_wear_power) if i0 > s0]
        for n, ratio in jumps:
            why.append(f"at {kmh:g} km/h `{n}` starts at {ratio:.3g} x its settled wear rate: right after the step a steered "
                       "axle slips by its whole steer angle before the vehicle has turned, and the slip then falls as the "
                       "yaw rate builds up")
        ratio = run.cumulative_wear_ratio_to_settled
        why.append(f"at {kmh:g} km/h the 2 % settling time is {run.settling_time:.2f} s; over the {data.duration:g} s "
                   "shown, the cumulative wear is " + ", ".join(f"{n} {r:.2f}" for n, r in zip(names, ratio))
                   + " x the settled rate times the time")
    parts.append("**Why (computed from the numbers):**\n" + "\n".join(f"- {w}." for w in why))
    parts.append(f"Steering input steps to {math.degrees(data.steer):g} deg at t = 0, from straight running; exact "
                 f"solution of the linear model (matrix exponential), cumulative wear over {data.duration:g} s "
                 "(friction power C alpha^2 V F_N/F_N0 integrated in time, exact).")
    rows = []
    for run in data.runs:
        for i, n in enumerate(names):
            rows.append([f"{run.speed * 3.6:g}", n, f"{run.settling_time:.2f}", f"{run.settled_wear_power[i]:.4g}",
                         f"{run.overshoot_percent[i]:+.1f} %", f"{run.cumulative_wear[i]:.4g}",
                         f"{run.cumulative_wear_ratio_to_settled[i]:.3f}"])
    parts.append("| speed [km/h] | axle | 2 % settling time [s] | settled wear rate (steady state) [N m/s] | peak over settled | "
                 f"cumulative wear over {data.duration:g} s [N m] | cumulative / (settled rate x time) |\n"
                 "|---|---|---|---|---|---|---|\n" + "\n".join("| " + " | ".join(r) + " |" for r in rows))
    parts.append("![step response: yaw rate, side slip, wear rate and cumulative wear](transient.png)")
    return "\n\n".join(parts)


@figure
def figure_of(data: TransientSection, study_name: str) -> bytes:
    names = data.axles
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5))
    for k, run in enumerate(data.runs):
        r = run.response
        t = np.array(r["time"])
        lab = f"{run.speed * 3.6:g} km/h"
        style = STYLES[k % len(STYLES)]
        ax[0, 0].plot(t, np.degrees(r["yaw_rate"]), style, color=COLOURS[k % len(COLOURS)], label=lab)
        ax[0, 1].plot(t, np.degrees(r["beta"]), style, color=COLOURS[k % len(COLOURS)], label=lab)
        power = np.array(r["wear_power"])
        top = max(run.settled_wear_power)
        cum = np.array(r["cumulative_wear"])
        for i, n in enumerate(names):
            ax[1, 0].plot(t, power[:, i] / top, style, color=COLOURS[(i + 3) % len(COLOURS)], label=f"{n}, {lab}")
            ax[1, 1].plot(t, cum[:, i], style, color=COLOURS[(i + 3) % len(COLOURS)], label=f"{n}, {lab}")
    ax[0, 0].set_ylabel("yaw rate [deg/s]")
    ax[0, 1].set_ylabel("vehicle side slip beta [deg]")
    peak = max(max(run.peak_wear_power) / max(run.settled_wear_power) for run in data.runs)
    if peak > 5:  # a large initial jump (low speed) would flatten everything else
        ax[1, 0].set_yscale("log")
        ax[1, 0].set_ylim(bottom=1e-3)
    ax[1, 0].set_ylabel("wear rate / largest settled rate\nat that speed [-]" + (" (log scale)" if peak > 5 else ""))
    ax[1, 1].set_ylabel("cumulative wear [N m] (log scale)")
    ax[1, 1].set_yscale("log")
    for a in ax.ravel():
        a.set_xlabel("time after the step [s]")
        a.grid(True, alpha=0.3)
    ax[0, 0].legend(fontsize=8)
    ax[0, 1].legend(fontsize=8)
    ax[1, 0].legend(fontsize=7, ncol=2)
    ax[1, 1].legend(fontsize=7, ncol=2)
    fig.suptitle(f"{study_name}: response to a {math.degrees(data.steer):g} deg step steer", fontsize=10)
    fig.tight_layout()
    return to_png(fig, layout=False)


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
