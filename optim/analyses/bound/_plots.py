"""The bound's PNG figure (matplotlib): the ideal steering relation against speed beside the fixed ones."""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from optim.reporting._figures import figure
from optim.reporting._plots import COLOURS, plt, to_png

if TYPE_CHECKING:
    from optim.analyses.bound._sections import BoundSection


@figure
def steer_relation(speeds_kmh: Sequence[float], curves: dict, levels: dict, title: str, ref: str = "1") -> bytes:
    """Steering relation [-] against speed: speed-dependent ``curves`` (label -> values) and constant ``levels``."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for k, (label, values) in enumerate(curves.items()):
        ax.plot(speeds_kmh, values, "-o", ms=4, color=COLOURS[k % len(COLOURS)], label=label)
    styles = ["--", ":", "-."]
    for k, (label, value) in enumerate(levels.items()):
        ax.axhline(value, ls=styles[k % len(styles)], color=COLOURS[(len(curves) + k) % len(COLOURS)], label=label)
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel(f"steering relation delta_j / delta_{ref} [-]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return to_png(fig)


def relation_figure(data: BoundSection, speeds: Sequence[float], study_name: str) -> bytes:
    """The section's figure: each ideal relation [-] against speed ``speeds`` [m/s], with the baseline's (and the
    fixed optimum's) constant relations."""
    sol = data.solution
    ref = sol.steerable[0]
    curves = {f"ideal {name}/{ref} (convex bound, {data.measure})": ratio for name, ratio in sol.steer_ratio.items()}
    levels = {}
    for relation, label in ((data.relation_optimum, "fixed optimum"), (data.relation_baseline, "baseline")):
        for name, s in (relation or {}).items():
            if s is not None:
                levels[f"{label} {name}/{ref} = {s:.4f}"] = s
    return steer_relation([v * 3.6 for v in speeds], curves, levels, f"{study_name}: steering relation against speed", ref)
