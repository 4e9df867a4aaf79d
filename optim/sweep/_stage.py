"""The sweep stage (``optim.stages._sweep`` registers it): a batch sweep of the design variables, its heat maps and
best designs, in front of the runner (``_runner``, stored rows) and the reducer (``_reduce``, ``store: reduced``).

Rows go to ``<out>/sweep/chunks/part-NNNNN.parquet`` as they are computed; results.json gets a
summary and the best designs. CLI options: ``--resume`` (keep finished chunks), ``--workers N``
(local process pool; 0 or 1 computes in-process), ``--scheduler ADDRESS`` (a Dask cluster).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from optim.inputs._errors import StudyError
from optim.results import StageResult
from optim.runtime._fingerprint import fingerprint
from optim.sweep._plots import heat_map_grids, heat_maps
from optim.sweep._report import FIGURE, markdown, reduced_markdown, with_objective_unit
from optim.sweep._sections import ReducedSweep, RowSweep, SweepSection, best_designs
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
SECTION = SweepSection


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


def _run_reduced(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    """The stage for ``store: reduced``: the summary, report section and heat maps of ``optim.sweep._reduce``."""
    optimum = _optimum(core)
    spec = _spec(study)
    opts = ctx.options
    from optim.sweep import _reduce as reduce  # start-up time: pyarrow and the sweep's modules load only when used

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


def check(study: Study) -> list:
    """Semantic checks of this stage's block: [(dotted location, message)] (called by optim.pipeline)."""
    return sweep_errors(study.config)
