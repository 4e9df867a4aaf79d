"""The Pareto stage's PNG figure (matplotlib): wear against the signed handling change."""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from optim.analyses.pareto._report import handling_label
from optim.analyses.pareto._sections import ParetoSection
from optim.reporting._figures import figure
from optim.reporting._plots import COLOURS, plt, to_png


def front_figure(data: ParetoSection, study_name: str) -> bytes:
    """``pareto_front.png``: every trial, the front, the baseline and the single-objective optimum."""
    # the front minimises the size of the handling change; the plot shows which way it goes
    pts = [(r.wear, r.handling_change_signed_percent) for r in data.trials if r.feasible]
    infeasible = [(r.wear, r.handling_change_signed_percent) for r in data.trials if r.feasible is False]
    front = [(r.wear, r.handling_change_signed_percent) for r in data.front]
    marks = {"baseline": (data.baseline.handling_change_signed_percent, data.baseline.wear)}
    if data.optimum is not None:
        marks["single-objective optimum (IPOPT)"] = (data.optimum.handling_change_signed_percent, data.optimum.wear)
    return pareto_front(pts, front, marks, handling_label(data, signed=True), f"{study_name}: wear against handling", infeasible)


@figure
def pareto_front(points: ArrayLike, front: ArrayLike, marks: dict, xlabel: str, title: str, infeasible: ArrayLike = ()) -> bytes:
    """Wear [N m] against the signed handling change [%]: trials, the Pareto front, marked designs (label -> (h, f)).

    Left: every trial (infeasible ones as crosses, in the legend); right: zoomed on the front.
    The front minimises the size of the change, so it may have a branch on each side of 0.
    """
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    points = np.asarray(points, float).reshape(-1, 2)
    front = np.asarray(front, float).reshape(-1, 2)
    infeasible = np.asarray(infeasible, float).reshape(-1, 2)
    for ax in axes:
        if len(infeasible):
            ax.plot(infeasible[:, 1], infeasible[:, 0], "x", ms=3, color="tab:red", alpha=0.5,
                    label="infeasible trials (outside the constraints)")
        if len(points):
            ax.plot(points[:, 1], points[:, 0], ".", ms=4, color="0.7", label="feasible trials")
        if len(front):
            order = np.argsort(front[:, 1])
            ax.plot(front[order, 1], front[order, 0], "-o", ms=4, color=COLOURS[0], label="Pareto front")
        for k, (name, (h, f)) in enumerate(marks.items()):
            ax.plot([h], [f], "*sD^"[k % 4], ms=11, color=COLOURS[(k + 1) % len(COLOURS)], label=name)
        ax.axvline(0.0, color="0.5", lw=0.8)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("wear objective [N m]")
        ax.grid(True, alpha=0.3)
    if len(front):
        ref = np.vstack([front] + [np.array([[f, h]]) for h, f in marks.values()])
        lo, hi = ref.min(axis=0), ref.max(axis=0)
        pad = 0.08 * np.maximum(hi - lo, 1e-9 * np.maximum(1.0, np.abs(hi)))
        axes[1].set_xlim(lo[1] - pad[1], hi[1] + pad[1])
        axes[1].set_ylim(lo[0] - pad[0], hi[0] + pad[0])
    axes[0].set_title("all trials")
    axes[1].set_title("the front (zoomed)")
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    return to_png(fig)
