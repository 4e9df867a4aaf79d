"""The sweep's report text (report.md's "Design sweep" section), from its typed section."""
from __future__ import annotations

import re
from typing import TYPE_CHECKING

from models.maneuvers import KINDS as MANEUVER_KINDS
from optim.objectives import MEASURES

if TYPE_CHECKING:
    from optim.results import Optimum
    from optim.runtime._deadline import Stopped
    from optim.sweep._sections import ReducedSweep, RowSweep, SweepDesign

FIGURE = "sweep_heat_maps.png"


def with_objective_unit(text: str, measure: str) -> str:
    """The sweep's objective in the measure's unit (the tables are written in N m, the Eq. 11 index's)."""
    unit = MEASURES[measure].UNIT
    if unit == "N m":
        return text
    text = text.replace("objective [N m]", f"objective [{unit}]")
    return re.sub(r"(objective|optimum has) ([-+0-9.eE]+) N m", rf"\1 \2 {unit}", text)


def _fmt(v: float | None) -> str:
    return "-" if v is None else f"{v:.5g}"


def _best_table(best: list[SweepDesign], labels: list[str], units: list[str]) -> str:
    """The report's table of the best sampled designs."""
    header = ["rank", "design"] + [f"{lab} [{u}]" for lab, u in zip(labels, units)] + ["objective [N m]", "change", "understeer gradient [rad s^2/m]"]
    rows = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r, b in enumerate(best, 1):
        rows.append("| " + " | ".join([str(r), str(b.design_index)] + [f"{b.design[lab]:.4f}" for lab in labels]
                                      + [_fmt(b.objective), f"{b.objective_change_percent:+.2f} %",
                                         f"{b.understeer_gradient:.4g}"]) + " |")
    return "\n".join(rows)


def best_line(b: SweepDesign, values: list, optimum: Optimum | None) -> str:
    """The report's sentence on the best sampled design ``b`` (against the IPOPT optimum on one radius)."""
    line = f"Best sampled design: objective {_fmt(b.objective)} N m ({b.objective_change_percent:+.2f} % against the baseline)"
    if optimum is not None and len(values) == 1:
        f_opt = optimum.objective
        gap = 100 * (f_opt - b.objective) / b.objective
        where = "the same" if gap == 0 else f"{abs(gap):.3f} % {'below' if gap < 0 else 'above'} it"
        line += f"; the IPOPT optimum has {_fmt(f_opt)} N m, {where}"
    return line + "."


def markdown(s: RowSweep, optimum: Optimum | None, labels: list[str], units: list[str], kind: str) -> str:
    """The report section of a stored sweep (``store: rows``); ``optimum``: the core's."""
    what = " / ".join(MANEUVER_KINDS[kind].describe(v) for v in s.values)
    lines = [
        "## Design sweep",
        f"{s.method} sample of {s.n_designs} designs over the variables' bounds x {len(s.speeds)} speeds x "
        f"{what}: {s.n_rows} rows in {s.n_chunks} Parquet chunks (`{s.files}`, one row per design x "
        f"{s.value_column} x speed). Computed {s.chunks_computed} chunks "
        f"({s.executor}, backend `{s.backend}`); {s.chunks_resumed} chunks kept from an earlier run.",
        f"{s.n_feasible} designs are feasible (a steady state at every speed, the study's constraints met)."
        + (" The objective of a design is its mean over the radii." if len(s.values) > 1 else ""),
    ]
    if s.best:
        lines.append(best_line(s.best[0], s.values, optimum))
        lines.append(_best_table(s.best, labels, units))
    if len(labels) >= 2:
        lines.append(f"Heat maps: the lowest objective of the feasible designs in each bin of a pair of variables "
                     f"(minimum over the other variables).\n\n![objective heat maps]({FIGURE})")
    return "\n\n".join(_stopped(lines, s.stopped))


def _stopped(lines: list, stopped: Stopped | None) -> list:
    """The section's lines with, after its first paragraph, where the sweep stopped at its time limit."""
    if stopped is None:
        return lines
    note = stopped.sentence("the section covers", "Rerun with `--resume` to compute the rest: what is done is kept.")
    return [lines[0], note, *lines[1:]]


def _per_instruction(s: ReducedSweep) -> str:
    """", 8 designs per instruction" when the run evaluated on the vector path (``optim.sweep._saturating.FastPass``)."""
    width = s.extra.get("vector_width") or 0
    return f", {width} designs per instruction" if width > 1 else ""


def reduced_markdown(s: ReducedSweep, optimum: Optimum | None, labels: list[str], units: list[str]) -> str:
    """The report section of a reduced sweep (``store: reduced``); ``optimum``: the core's."""
    r, c = s.reduced, s.reduced.counts
    lines = ["## Design sweep (reduced: no rows stored)",
             f"{s.method} sample of {s.n_designs} designs x {len(s.speeds)} speeds x {len(s.values)} "
             f"{'radii' if s.value_column == 'radius' else 'steering inputs' if s.value_column else 'routes (their equivalent stations)'}: {s.n_points:.4g} design-speed points, "
             f"reduced on the workers as they were computed ({s.n_chunks} chunks, {s.executor}, backend "
             f"`{s.backend}`{_per_instruction(s)}; {s.chunks_resumed} chunks kept from an earlier run). Kept: counts, the {len(s.best)} best designs, "
             f"the heat-map minima and log histograms (quantiles within {100 * r.quantile_rtol:.2g} % relative).",
             f"Designs: {c.feasible} feasible, {c.no_steady_state} without a steady state at some speed, "
             f"{c.constraint_broken} breaking a constraint."]
    qs = r.quantile_levels
    head = ["quantity"] + [f"q{100 * q:g} %" for q in qs]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head),
            "| objective [N m] (feasible designs) | " + " | ".join(_fmt(v) for v in r.objective.quantiles) + " |"]
    for axle, w in r.wear.items():
        rows.append(f"| wear {axle} [N m] (feasible designs x speeds) | " + " | ".join(_fmt(v) for v in w.quantiles) + " |")
    lines.append("\n".join(rows))
    if s.best:
        lines.append(best_line(s.best[0], s.values, optimum))
        lines.append(_best_table(s.best, labels, units))
    if len(labels) >= 2 and s.best:
        lines.append("Heat maps: the lowest objective of the feasible designs in each bin of a pair of variables "
                     f"(minimum over the other variables), reduced chunk by chunk.\n\n![objective heat maps]({FIGURE})")
    return "\n\n".join(_stopped(lines, s.stopped))
