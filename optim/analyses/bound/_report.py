"""The bound's report text (report.md's "Convex lower bound" section), from its typed sections."""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from optim.objectives import MEASURES
from optim.objectives import label as measure_label
from optim.reporting._numbers import rounding_text

if TYPE_CHECKING:
    from optim.analyses.bound._sections import BoundSection
    from optim.routes._sections import DutyBound
    from optim.runtime._deadline import Stopped

FIGURE = "bound_steer_relation.png"
NOT_APPLIES = ("The bound is built on the small-angle model, the study on the exact kinematics: it does not certify the "
               "exact-kinematics optimum, and the gaps compare objectives of two models (docs/kinematics.md).")


def stopped_markdown(stopped: Stopped, solver: str) -> str:
    """The section when the convex solver reached its time limit: no number."""
    return ("## Convex lower bound\n\n" + stopped.sentence("the solver finished")
            + f" The convex solver (cvxpy {solver}) had not converged: an unconverged iterate bounds nothing, so no "
            "bound is reported. Raise `bound.timeout_s` to compute it.")


def route_markdown(d: DutyBound) -> str:
    """The section of a route study: steering free at every station of its routes."""
    what = "Eq. 11 wear" if MEASURES[d.measure].BASIS == "index" else "lateral friction work"
    gap = f"{d.gap_percent:.3g} % above it" if d.gap_percent is not None else "not above it (no cornering wear)"
    text = ("## Convex lower bound\n\n"
            f"If {', '.join(d.steerable)} steered freely at each of the route's {d.stations} stations, the "
            f"`{d.measure}` {what} per metre would be at least {d.fun:.6g} (cvxpy {d.solver}, "
            f"{d.status}); the {d.design}'s fixed linkage ({d.objective:.6g}) is {gap}. "
            "See docs/routes.md and docs/wear-measures.md.")
    if d.basis.applies is False:
        text += f"\n\nThe bound is the linear small-angle model's and does not bound this objective: {d.basis.reason}."
    return text


def _f(v: float | None, d: int = 6) -> str:  # a number the table shows (None only where the row is left out)
    return "-" if v is None or not np.isfinite(v) else f"{v:.{d}g}"


def markdown(d: BoundSection, speeds: Sequence[float], speed_weights: Sequence[float], axle_names: Sequence[str],
             chosen: Sequence[int], optimum_wear: np.ndarray | None) -> str:
    """The section of a fixed-path study. ``speeds`` [m/s] and their objective weights, the vehicle's axles, the
    objective's chosen axles (indices) and the core optimum's wear (n_speeds x n_axles; None without an optimum)."""
    sol = d.solution
    unit = MEASURES[d.measure].UNIT
    lines = [
        "## Convex lower bound",
        f"Every axle of {', '.join(sol.steerable)} steers on its own at each speed (delta_j free, beta free, "
        f"yaw rate V/R): the least `{d.measure}` wear that satisfies the lateral force and yaw moment balance is a "
        + ("convex QP" if MEASURES[d.measure].REDUCE == "sum" else "second-order cone program over all speeds at once")
        + f", solved with cvxpy ({sol.solver}, status {d.status}; equilibrium residual "
        f"{rounding_text(sol.equilibrium_residual)}). A fixed linkage is one feasible point of it, so no fixed steering relation of "
        f"this vehicle ({d.vehicle}'s geometry and tyres) can wear less; handling constraints are not imposed on the bound.",
        "",
        f"The objective: {measure_label(d.measure)}.",
        "",
        f"| design | objective [{unit}] | gap to bound [{unit}] | gap [% of bound] |",
        "|---|---|---|---|",
        f"| convex bound (active steering) | {_f(d.bound)} | 0 | 0 |",
    ]
    if d.optimum_objective is not None:
        lines.append(f"| fixed optimum (IPOPT) | {_f(d.optimum_objective)} | {_f(d.gap, 4)} | {d.gap_percent:.4f} |")
    lines.append(f"| baseline | {_f(d.baseline_objective)} | {_f(d.baseline_gap, 4)} | {d.baseline_gap_percent:.4f} |")
    if sol.steer_ratio:
        lines += ["", *_relation_table(d, speeds, speed_weights, axle_names, chosen, optimum_wear)]
    if d.basis is not None:
        lines += ["", NOT_APPLIES]
    return "\n".join(lines)


def _relation_table(d: BoundSection, speeds: Sequence[float], speed_weights: Sequence[float], axle_names: Sequence[str],
                    chosen: Sequence[int], optimum_wear: np.ndarray | None) -> list[str]:
    """The ideal steering relation per speed beside the fixed ones, and what it rests on."""
    sol = d.solution
    ref = sol.steerable[0]
    unit = MEASURES[d.measure].UNIT
    others = list(sol.steer_ratio)
    lines = [f"Ideal speed-dependent steering relation s_j(V) = delta_j/delta_{ref} (what an actively steered axle would do) "
             "beside the fixed relations:", ""]
    header = ["speed [km/h]", "beta [mrad]", f"delta_{ref} [mrad]"] + [f"delta_{n} [mrad]" for n in others] \
        + [f"ideal s_{n}" for n in others] + [f"fixed optimum s_{n}" for n in others if d.relation_optimum is not None] \
        + [f"chosen axles' measure, bound [{unit}]"] \
        + ([f"chosen axles' measure, optimum [{unit}]"] if optimum_wear is not None else [])
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    chosen = list(chosen)
    for k, v in enumerate(speeds):
        fixed = sol.steer_determined[k]  # else the steering (and beta) at this speed is arbitrary
        row = [f"{v * 3.6:g}", _f(1e3 * sol.beta[k], 4) if fixed else "-",
               _f(1e3 * sol.delta[k][axle_names.index(ref)], 4) if fixed else "-"]
        row += [_f(1e3 * sol.delta[k][axle_names.index(n)], 4) if fixed else "-" for n in others]
        row += [_f(sol.steer_ratio[n][k], 5) for n in others]
        if d.relation_optimum is not None:
            row += [_f(d.relation_optimum[n], 5) for n in others]
        weighted = speed_weights[k] > 0
        row.append(_f(float(np.sum(np.array(sol.wear[k])[chosen])), 5) if weighted else "-")
        if optimum_wear is not None:
            row.append(_f(float(np.sum(optimum_wear[k][chosen])), 5))
        lines.append("| " + " | ".join(row) + " |")
    if MEASURES[d.measure].REDUCE == "max":
        lines += ["", f"For `{d.measure}` only the worst axles' sums count, so the steering at speeds of little wear hardly "
                  "moves the bound; the relation shown minimises the bound's Lagrangian (the multiplier-weighted axle "
                  "sums under the equilibrium rows) and, where that leaves a choice, the total wear."]
    if not all(sol.steer_determined):
        lines += ["", "Where the ideal relation shows '-', the wear does not fix the steering at that speed (a steering change "
                  "that keeps the equilibrium leaves every chosen slip angle unchanged - on two axles the force and moment "
                  "balance alone fix both slip angles - or the speed has weight 0): any relation wears the same there."]
    if any(sol.steer_determined):
        lines += ["", f"![ideal and fixed steering relation against speed]({FIGURE})"]
    return lines
