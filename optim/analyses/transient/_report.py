"""The transient stage's report text, from its typed section (``TransientSection``)."""
from __future__ import annotations

import math

from optim.analyses.transient._sections import TransientSection
from optim.reporting._mdtext import md_text


def markdown(data: TransientSection) -> str:
    """The report's section: the claim, its verdict and checks, why (from the numbers) and the table."""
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
        ratios = run.cumulative_wear_ratio_to_settled
        why.append(f"at {kmh:g} km/h the 2 % settling time is {run.settling_time:.2f} s; over the {data.duration:g} s "
                   "shown, the cumulative wear is " + ", ".join(f"{n} {r:.2f}" for n, r in zip(names, ratios))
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


def exact_kinematics_note(model: str) -> str:
    """What a study on the exact kinematics reads below the section: the step response is the small-angle one's."""
    return ("\n\nThe step response is the linear single-track model's on the small-angle kinematics; the study's "
            f"steady states are on the exact kinematics ({model}; docs/kinematics.md).")
