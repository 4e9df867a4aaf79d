"""Stage ``sweep``: a batch sweep of the design variables (``optim.sweep``), its heat maps and best designs.

Rows go to ``<out>/sweep/chunks/part-NNNNN.parquet`` as they are computed; results.json gets a
summary and the best designs. CLI options: ``--resume`` (keep finished chunks), ``--workers N``
(local process pool; 0 or 1 computes in-process), ``--scheduler ADDRESS`` (a Dask cluster).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np

from models.maneuvers import KINDS as MANEUVER_KINDS
from optim._deadline import Stopped
from optim._errors import StudyError
from optim._fingerprint import fingerprint
from optim.objectives import MEASURES
from optim.results import S, Section, StageResult
from optim.sweep._plots import heat_maps
from optim.sweep._spec import SweepSpec
from optim.sweep._validate import sweep_errors
from optim.variables import KINDS

if TYPE_CHECKING:
    from optim.results import Optimum, SolveResult
    from optim.stages import RunContext
    from optim.study import Study
    from optim.sweep._model import SweepModel
    from optim.sweep._store import ChunkStore


KEY = "sweep"
BLOCK = SweepSpec
# keys a resume may change: rows of the report's table, and how the rows are computed (the backends agree
# within the stored precision, tests/optim/sweep)
RESUMABLE = ("best", "backend", "timeout_s")  # and the time limit of each run
FIGURE = "sweep_heat_maps.png"


@dataclass(frozen=True)
class SweepDesign(Section):
    """One of the best sampled designs (feasible at every radius)."""

    design_index: int
    design: dict  # label -> value (SI)
    objective: float  # N m (the mean over the radii)
    objective_change_percent: float  # against the baseline design
    understeer_gradient: float  # rad s^2/m


class SweepSection(Section):
    """The typed ``sweep`` section: a ``RowSweep`` or a ``ReducedSweep``; ``from_dict`` picks by ``store``."""

    @classmethod
    def from_dict(cls: type[S], d: dict) -> S:
        if cls is SweepSection:
            kind = ReducedSweep if d.get("store") == "reduced" else RowSweep
            return cast(S, kind.from_dict(d))  # S is SweepSection here, of which both are subclasses
        return super().from_dict(d)


@dataclass(frozen=True)
class RowSweep(SweepSection):
    """results.json ``sweep`` of a stored sweep (``store: rows``): the run of ``optim.sweep._runner`` and the best designs.

    ``extra``: what a newer runner records beyond these fields (kept, in results.json, after them).
    """

    method: str
    n_designs: int
    n_rows: int
    rows_per_design: int
    values: list  # radii [m] or steering inputs [rad]
    value_column: str
    speeds: list  # m/s
    chunk_size: int
    n_chunks: int
    chunks_resumed: int
    chunks_computed: int
    backend: str
    executor: str
    wall_time: float  # s
    rows_per_second: float | None
    columns: list
    files: str
    design_files: str | None  # with design_table: true
    precision: str
    float_rtol: float
    compression: str
    bytes: int
    extra: dict
    n_feasible: int
    objective_baseline: float  # N m
    best: list[SweepDesign]
    stopped: Stopped | None = None  # the sweep stopped at its time limit: the rows done (the others: --resume)
    OPTIONAL = ("design_files", "stopped")


@dataclass(frozen=True)
class ReducedSweep(SweepSection):
    """results.json ``sweep`` of a reduced sweep (``store: reduced``): no rows; ``reduced`` holds the counts,
    quantiles, histograms and heat-map minima (``optim.sweep._reduce.summarise``). ``extra``: as ``RowSweep``'s."""

    store: str  # "reduced"
    method: str
    n_designs: int
    n_points: int
    points_per_design: int
    values: list
    value_column: str
    speeds: list
    chunk_size: int
    n_chunks: int
    chunks_resumed: int
    chunks_computed: int
    backend: str
    executor: str
    wall_time: float
    points_per_second: float | None
    state_file: str
    extra: dict
    n_feasible: int
    objective_baseline: float
    best: list[SweepDesign]
    reduced: dict
    stopped: Stopped | None = None  # the sweep stopped at its time limit: the points done (the others: --resume)
    OPTIONAL = ("stopped",)


SECTION = SweepSection


def best_designs(labels: list[str], index: np.ndarray, objective: np.ndarray, designs: np.ndarray, understeer: np.ndarray,
                 f_base: float) -> list[SweepDesign]:
    return [SweepDesign(int(i), dict(zip(labels, map(float, d))), float(f), 100.0 * (f - f_base) / f_base, float(u))
            for i, f, d, u in zip(index, objective, designs, understeer)]


def applies(study: Study) -> bool:
    return study.block(KEY) is not None


def per_design(store: ChunkStore, model: SweepModel, speed0: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(design_index, objective, feasible, understeer_gradient) per design: the mean objective over the
    radii (one value with a single radius), feasible at every radius."""
    cols = ["design_index", "objective", "feasible", "understeer_gradient"]
    if store.designs_per_design:  # design_table: true: one row per design x radius already
        t = store.read_designs(columns=cols)
    else:
        t = store.read(columns=cols, filters=[("speed", "==", speed0)])
    idx = t["design_index"].to_numpy()
    order = np.argsort(idx, kind="stable")
    nv = len(model.values)
    idx = idx[order].reshape(-1, nv)[:, 0]
    obj = t["objective"].to_numpy()[order].reshape(-1, nv).mean(axis=1)
    feas = t["feasible"].to_numpy()[order].reshape(-1, nv).all(axis=1)
    ug = t["understeer_gradient"].to_numpy()[order].reshape(-1, nv)[:, 0]
    return idx, obj, feas, ug


def _spec(study: Study) -> SweepSpec:
    spec = study.block(KEY)
    if not isinstance(spec, SweepSpec):  # the stage runs only where the study has the block
        raise RuntimeError("the sweep stage runs only on a study with a sweep block")
    return spec


def _optimum(core: SolveResult) -> Optimum:
    if core.optimum is None:  # the block's check requires design variables, and with them the core has an optimum
        raise RuntimeError("a sweep needs the core's optimum (a design block)")
    return core.optimum


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    spec = _spec(study)
    if spec.store == "reduced":  # no rows: reduced on the workers (optim.sweep._reduce)
        return _run_reduced(study, core, ctx)
    opts = ctx.options
    try:
        from optim.sweep._runner import run_sweep  # start-up time: pyarrow and the sweep's modules load only when used

        summary, store, D, model = run_sweep(study, spec, ctx.out / "sweep", fingerprint(study), resume=opts.resume,
                                             workers=opts.workers, scheduler=opts.scheduler, progress=opts.progress)
    except ValueError as exc:
        raise StudyError(f"sweep: {exc}") from None
    idx, obj, feas, ug = per_design(store, model, model.speeds[0])
    held = np.concatenate([np.arange(*store.bounds(k)) for k in store.done()])  # every design, unless stopped
    if len(idx) != len(held) or np.any(idx != held) or ("stopped" not in summary and len(idx) != len(D)):
        raise RuntimeError("sweep chunks do not hold every design exactly once")
    D = D[idx]
    labels = model.variables
    units = [KINDS[v.kind].UNIT for v in study.variables]
    bounds = [v.bounds for v in study.variables]
    good = np.flatnonzero(feas & np.isfinite(obj))
    order = good[np.argsort(obj[good], kind="stable")][: spec.best]
    optimum = _optimum(core)
    f_base = model.objective([optimum.design_baseline[lab] for lab in labels])
    best = best_designs(labels, idx[order], obj[order], D[order], ug[order], f_base)
    data = RowSweep.from_dict({**summary, "n_feasible": int(len(good)), "objective_baseline": f_base, "best": best})
    figures = {}
    marks = {"IPOPT optimum": [optimum.design[lab] for lab in labels],
             "baseline": [optimum.design_baseline[lab] for lab in labels]}
    if len(labels) >= 2 and len(good):  # D: the designs computed (every one, unless the sweep stopped)

        figures[FIGURE] = heat_maps(D[good], obj[good], labels, units, bounds, best=D[order[0]], marks=marks,
                                    title=f"{study.name}: {study.objective.measure} objective, minimum over the other variables"
                                          f" ({len(good)} feasible of {len(D)} designs)")
    text = with_objective_unit(markdown(data, optimum, labels, units, study.maneuver.kind), study.objective.measure)
    return StageResult(KEY, data=data, markdown=text, figures=figures)


def with_objective_unit(text: str, measure: str) -> str:
    """The sweep's objective in the measure's unit (the tables are written in N m, the Eq. 11 index's)."""


    unit = MEASURES[measure].UNIT
    if unit == "N m":
        return text
    text = text.replace("objective [N m]", f"objective [{unit}]")
    return re.sub(r"(objective|optimum has) ([-+0-9.eE]+) N m", rf"\1 \2 {unit}", text)


def _run_reduced(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    """The stage for ``store: reduced``: the summary, report section and heat maps of ``optim.sweep._reduce``."""
    optimum = _optimum(core)
    spec = _spec(study)
    opts = ctx.options
    from optim.sweep import _reduce as reduce  # start-up time: pyarrow and the sweep's modules load only when used
    from optim.sweep._plots import heat_map_grids

    try:
        summary, red, model, source = reduce.run_reduced(study, spec, ctx.out / "sweep", resume=opts.resume,
                                                         workers=opts.workers, progress=opts.progress)
    except ValueError as exc:
        raise StudyError(f"sweep: {exc}") from None
    labels = model.variables
    units = [KINDS[v.kind].UNIT for v in study.variables]
    f_base = model.objective([optimum.design_baseline[lab] for lab in labels])
    best = best_designs(labels, red.best_index, red.best_objective, red.best_design, red.best_understeer, f_base)
    data = ReducedSweep.from_dict({**summary, "n_feasible": red.counts["feasible"], "objective_baseline": f_base,
                                   "best": best, "reduced": reduce.summarise(red, model, source)})
    figures = {}
    if len(labels) >= 2 and best:
        marks = {"IPOPT optimum": [optimum.design[lab] for lab in labels],
                 "baseline": [optimum.design_baseline[lab] for lab in labels]}
        q95 = red.objective_hist.quantiles([0.95])[0]
        grids = [np.where(np.isfinite(h), h, np.nan) for h in red.heat]
        figures[FIGURE] = heat_map_grids(grids, source.heat_edges(), (best[0].objective, q95), labels, units,
                                         best=red.best_design[0], marks=marks,
                                         title=f"{study.name}: {study.objective.measure} objective, minimum over the other "
                                               f"variables ({red.counts['feasible']} feasible of {red.counts['designs']} designs)")
    return StageResult(KEY, data=data, markdown=with_objective_unit(reduced_markdown(data, optimum, labels, units),
                                                                    study.objective.measure), figures=figures)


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


def reduced_markdown(s: ReducedSweep, optimum: Optimum | None, labels: list[str], units: list[str]) -> str:
    """The report section of a reduced sweep (``store: reduced``); ``optimum``: the core's."""
    r, c = s.reduced, s.reduced["counts"]
    lines = ["## Design sweep (reduced: no rows stored)",
             f"{s.method} sample of {s.n_designs} designs x {len(s.speeds)} speeds x {len(s.values)} "
             f"{'radii' if s.value_column == 'radius' else 'steering inputs' if s.value_column else 'routes (their equivalent stations)'}: {s.n_points:.4g} design-speed points, "
             f"reduced on the workers as they were computed ({s.n_chunks} chunks, {s.executor}, backend "
             f"`{s.backend}`; {s.chunks_resumed} chunks kept from an earlier run). Kept: counts, the {len(s.best)} best designs, "
             f"the heat-map minima and log histograms (quantiles within {100 * r['quantile_rtol']:.2g} % relative).",
             f"Designs: {c['feasible']} feasible, {c['no_steady_state']} without a steady state at some speed, "
             f"{c['constraint_broken']} breaking a constraint."]
    qs = r["quantile_levels"]
    head = ["quantity"] + [f"q{100 * q:g} %" for q in qs]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head),
            "| objective [N m] (feasible designs) | " + " | ".join(_fmt(v) for v in r["objective"]["quantiles"]) + " |"]
    for axle, w in r["wear"].items():
        rows.append(f"| wear {axle} [N m] (feasible designs x speeds) | " + " | ".join(_fmt(v) for v in w["quantiles"]) + " |")
    lines.append("\n".join(rows))
    if s.best:
        lines.append(best_line(s.best[0], s.values, optimum))
        lines.append(_best_table(s.best, labels, units))
    if len(labels) >= 2 and s.best:
        lines.append("Heat maps: the lowest objective of the feasible designs in each bin of a pair of variables "
                     f"(minimum over the other variables), reduced chunk by chunk.\n\n![objective heat maps]({FIGURE})")
    return "\n\n".join(_stopped(lines, s.stopped))


def check(study: Study) -> list:
    """Semantic checks of this stage's block: [(dotted location, message)] (called by optim.pipeline)."""
    return sweep_errors(study.config)
