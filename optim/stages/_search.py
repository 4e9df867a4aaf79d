"""Stage ``search``: is the IPOPT optimum the best design within the bounds?

Evidence, all from the same casadi problem (``optim.problem.build_problem``):

1. optuna trials over the design variables (``optim.search._worker``), stored
   as they finish (journal file or ``--storage URL``), resumable, in
   ``--workers`` processes;
2. IPOPT from ``multistart`` starts spread over the bounds and from the
   ``polish`` best optuna trials, in worker processes;
3. for one or two variables, a dense grid of the objective.

The reported optimum is the best feasible IPOPT result of the core's run from
the baseline, the multistart and the polish. Local results agree when within
``AGREE`` relative of it; sampled points (optuna trials, grid points) cannot
reach it exactly and disagree only when one is better than it by more than
``AGREE`` (then IPOPT missed a better design).
"""
from __future__ import annotations

import datetime
import multiprocessing as mp
import os
import time
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from multiprocessing.process import BaseProcess
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np
import optuna
from optuna.trial import TrialState

from optim._caches import Caches
from optim._fingerprint import fingerprint
from optim._optimize import optimum_section, solve_local
from optim._procs import spawn_without_main
from optim._progress import bar as progress_bar
from optim.objectives import MEASURES
from optim.problem import FEASIBILITY_TOL, problem_of
from optim.results import Optimum, Section, StageResult
from optim.search import _grid as grid_mod
from optim.search import _multistart as multistart
from optim.search import _storage as storage
from optim.search import _worker as worker
from optim.search import validate
from optim.search._evaluate import Evaluator
from optim.search._plots import search_figure
from optim.search._spec import SearchSpec

if TYPE_CHECKING:
    from optim._options import RunOptions
    from optim.problem import Problem
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study


KEY = "search"
BLOCK = SearchSpec
# keys a resume may change: the count of trials to reach, a per-run time limit, and the IPOPT runs
# (recomputed on every run from the stored trials)
RESUMABLE = ("trials", "timeout", "multistart", "polish")
AGREE = 1e-6  # relative
POLL = 0.5  # s, progress of several workers
BASELINE_RUN = "IPOPT from the baseline"


@dataclass(frozen=True)
class Settings(Section):
    trials: int
    timeout: float | None
    sampler: str
    multistart: int
    spread: str
    polish: int
    seed: int | None
    workers: int


@dataclass(frozen=True)
class TrialCounts(Section):
    """How many optuna trials ended each way (interrupted: FAIL without a reason, re-run on resume)."""

    complete: int
    feasible: int
    infeasible: int
    failed: int
    interrupted: int
    reruns: int
    surplus: int
    running: int
    waiting: int


@dataclass(frozen=True)
class Trial(Section):
    """One optuna trial that finished (COMPLETE) or failed (FAIL)."""

    number: int
    state: str
    params: dict  # label -> value (SI)
    value: float | None  # the objective [N m]; no answer unless COMPLETE: nan (null in results.json)
    feasible: bool
    max_violation: float | None
    violated: list | None
    reason: str | None
    rerun_of: int | None
    worker: str | None


@dataclass(frozen=True)
class IpoptRun(Section):
    """An IPOPT run of the search: ``OptimizeResult.to_dict()`` (``extra``: what a solver adds), its
    feasibility, and for a polish the trial it started from."""

    name: str
    x: list
    fun: float
    status: str
    success: bool
    iterations: int
    wall_time: float
    message: str
    x0: list
    active_bounds: list
    active_constraints: list
    evaluations: dict
    feasible: bool
    max_violation: float
    extra: dict = field(default_factory=dict)
    trial: int | None = None
    OPTIONAL = ("trial",)


@dataclass(frozen=True)
class Best(Section):
    """The reported optimum: the best feasible IPOPT result."""

    source: str
    design: dict
    objective: float
    status: str


@dataclass(frozen=True)
class Candidate(Section):
    source: str
    kind: str  # local (IPOPT) or sampled
    design: dict
    objective: float
    relative_difference: float  # to the reported optimum
    status: str
    agrees: bool
    note: str


@dataclass(frozen=True)
class Agreement(Section):
    tolerance: float  # relative
    agree: bool
    issues: list
    core_is_best: bool


@dataclass(frozen=True)
class Resume(Section):
    """What resuming found (``optim.search._storage.prepare``) and reclaimed (``storage.reclaim``)."""

    resumed: bool
    stored_trials: int
    journal_bytes_cut: int
    marked_failed: list  # trial numbers left RUNNING by the interrupted run, marked FAIL
    enqueued: list  # interrupted trials enqueued again with their parameters


@dataclass(frozen=True)
class SampledBest(Section):
    design: dict
    objective: float  # N m


@dataclass(frozen=True)
class DenseGrid(Section):
    """``optim.search._grid.dense_grid``: the objective on a grid over the bounds (one or two variables)."""

    variables: list
    units: list
    points_per_variable: int
    axes: list
    step: list
    objective: list  # nan (null in results.json) without a steady state
    feasible: list
    n_feasible: int
    best: SampledBest | None = None  # the best feasible point, if any
    OPTIONAL = ("best",)


@dataclass(frozen=True)
class DenseSample(Section):
    """``optim.search._grid.dense_sample``: a scrambled Sobol sample of the bounds (three or more variables)."""

    variables: list
    points: int
    n_feasible: int
    best: SampledBest | None = None
    OPTIONAL = ("best",)


@dataclass(frozen=True)
class SearchSection(Section):
    """results.json ``search``: the trials, the IPOPT runs, the grid (or sample), and how they agree."""

    settings: Settings
    storage: str
    resume: Resume
    trial_counts: TrialCounts
    search_time: float  # s
    ipopt_time: float  # s
    trials: list[Trial]
    multistart: list[IpoptRun]
    polish: list[IpoptRun]
    grid: DenseGrid | None  # for one or two variables
    sample: DenseSample | None  # else
    best: Best
    candidates: list[Candidate]
    agreement: Agreement


SECTION = SearchSection


def applies(study: Study) -> bool:
    return study.block(KEY) is not None and bool(study.variables)


def _settings(block: SearchSpec, options: RunOptions) -> Settings:
    return Settings(trials=block.trials, timeout=block.timeout, sampler=block.sampler, multistart=block.multistart,
                    spread=block.spread, polish=block.polish, seed=block.seed if options.seed is None else options.seed,
                    workers=max(1, options.workers or 1))  # None (not given) or 0 (in-process): one worker, here


# ---------------------------------------------------------------- running the trials
def run_trials(args: worker.WorkerArgs, workers: int, problem: Problem | None = None) -> None:
    """One worker in this process, or ``workers`` spawned processes (each with its own storage connection)."""
    if workers == 1:
        worker.run(args, 0, problem)
        return

    ctx = mp.get_context("spawn")
    quiet = replace(args, progress=False)  # this process shows the workers' progress
    procs = [ctx.Process(target=worker.child_main, args=(quiet, k), name=f"optuna-worker-{k}") for k in range(workers)]
    with spawn_without_main():  # the workers need nothing of the calling script: it is not run again
        for p in procs:
            p.start()
    study = optuna.load_study(study_name=args.study_name, storage=storage.open_storage(args.storage))
    bar = progress_bar(total=args.trials, desc=f"optuna trials ({workers} workers)", unit="trial", disable=not args.progress, leave=False)
    try:
        while any(p.is_alive() for p in procs):
            n = len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))
            bar.update(min(n, args.trials) - bar.n)
            for p in procs:
                p.join(timeout=POLL / workers)
    except BaseException:
        for p in procs:
            p.terminate()
        for p in procs:
            p.join()
        raise
    finally:
        bar.close()
    bad = [(p.name, p.exitcode) for p in procs if p.exitcode != 0]
    if bad:
        raise RuntimeError("search worker(s) failed: " + ", ".join(f"{n} exit code {c}" for n, c in bad))


def trial_table(study: optuna.Study, labels: list[str]) -> tuple[list[dict], dict[str, int]]:
    """History for results.json and the counts of each kind of trial."""

    trials = study.get_trials(deepcopy=False)
    rows, counts = [], {"complete": 0, "feasible": 0, "infeasible": 0, "failed": 0, "interrupted": 0, "reruns": 0,
                        "surplus": 0, "running": 0, "waiting": 0}
    for t in trials:
        ua = t.user_attrs
        feasible = t.state == TrialState.COMPLETE and all(v <= FEASIBILITY_TOL for v in t.constraints.values())
        counts["reruns"] += "rerun_of" in ua and t.state == TrialState.COMPLETE
        if t.state == TrialState.COMPLETE:
            counts["complete"] += 1
            counts["feasible" if feasible else "infeasible"] += 1
        elif t.state == TrialState.FAIL:
            counts["failed" if "failure_reason" in ua else "interrupted"] += 1
        elif t.state == TrialState.PRUNED:
            counts["surplus"] += 1
        elif t.state == TrialState.RUNNING:
            counts["running"] += 1
        elif t.state == TrialState.WAITING:
            counts["waiting"] += 1
        if t.state in (TrialState.COMPLETE, TrialState.FAIL) and all(k in t.params for k in labels):
            rows.append({
                "number": t.number,
                "state": t.state.name,
                "params": {k: t.params[k] for k in labels},
                "value": t.value if t.state == TrialState.COMPLETE else float("nan"),
                "feasible": feasible,
                "max_violation": max(t.constraints.values(), default=0.0) if t.state == TrialState.COMPLETE else None,
                "violated": ua.get("violated"),
                "reason": ua.get("failure_reason") or ("interrupted" if "failure_reason" not in ua and t.state == TrialState.FAIL else None),
                "rerun_of": ua.get("rerun_of"),
                "worker": ua.get("worker"),
            })
    return rows, counts


# ---------------------------------------------------------------- the stage
@dataclass
class Started:
    """The storage made ready and the trials under way (``start``), before the stage itself runs."""

    settings: Settings
    spec: str
    found: dict
    reclaimed: dict
    ostudy: optuna.Study
    args: worker.WorkerArgs
    t0: float  # time.perf_counter() at the start
    when: datetime.datetime  # the same, as the trials' clock
    default: bool  # the run's own journal (no --storage)
    process: BaseProcess | None = None  # the forked single worker (None: the trials run in ``run``)

    def stop(self) -> None:
        """End the forked worker (the run failed before the stage collected it)."""
        if self.process is not None and self.process.is_alive():
            self.process.terminate()
            self.process.join()


def start(study: Study, out: Path, options: RunOptions, fork: bool = True, caches: Caches | None = None) -> Started:
    """Ready the storage and, with one worker and ``fork``, start the trials in a forked process.

    The trials need neither the core's optimum nor anything after it, so they run on the second
    core while this process computes the core (``optim.pipeline``); the same seeded sampler
    and designs give the same trials as in this process. The worker dies with the run
    (``optim._procs``); ``run`` waits for it. ``caches``: the run's (``optim._caches``), where the core
    finds the problem built here.
    """

    s = _settings(study.block(KEY), options)
    problem = problem_of(study, caches=caches)
    labels = [v.label for v in problem.variables]
    default = not options.storage
    spec = str(storage.default_journal(out)) if default else cast(str, options.storage)
    fp = fingerprint(study)
    found = storage.prepare(spec, study.name, options.resume, default, fp)
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    store = storage.open_storage(spec)
    ostudy = optuna.create_study(study_name=study.name, storage=store, direction="minimize", load_if_exists=True)
    if not found["resumed"]:
        ostudy.set_user_attr("fingerprint", fp)
        ostudy.set_user_attr("sampler", s.sampler)
    reclaimed = storage.reclaim(ostudy, store, labels, own=default) if found["resumed"] else {"marked_failed": [], "enqueued": []}
    args = worker.WorkerArgs(study, spec, study.name, s.sampler, s.seed, s.trials, s.timeout,
                             progress=options.progress)
    started = Started(s, spec, found, reclaimed, ostudy, args, time.perf_counter(), datetime.datetime.now(), default)
    if fork and s.workers == 1 and "fork" in mp.get_all_start_methods():
        started.process = mp.get_context("fork").Process(target=_forked_trials, args=(args, problem),
                                                          name="optuna-worker-0", daemon=True)
        started.process.start()
    return started


def _forked_trials(args: worker.WorkerArgs, problem: Problem) -> None:
    try:
        worker.child_main(args, 0, problem)
    except BaseException:  # noqa: BLE001 - quietly: the run finishes the trials itself, and reports the error there
        os._exit(1)


def _finish_trials(started: Started, problem: Problem) -> None:
    proc = started.process
    if proc is not None:
        try:
            proc.join()
        except BaseException:
            started.stop()
            raise
        if proc.exitcode == 0:
            return
        # the forked worker failed (a full disk, a crash): what is left runs here, where an error is reported
        # as the run's own (optim.rundir), after cutting a line torn by its death
        if started.default:
            storage.repair_journal(Path(started.spec))
    run_trials(started.args, started.settings.workers, problem if started.settings.workers == 1 else None)


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    block = study.block(KEY)
    problem = problem_of(study, caches=ctx.caches)
    labels = [v.label for v in problem.variables]
    started = ctx.started.get(KEY) or start(study, ctx.out, ctx.options, fork=False, caches=ctx.caches)
    s, spec, found, reclaimed, ostudy = started.settings, started.spec, started.found, started.reclaimed, started.ostudy
    _finish_trials(started, problem)
    search_time = time.perf_counter() - started.t0
    if started.process is not None:  # from the start to the last trial's end, not to this collection
        ends = [t.datetime_complete for t in ostudy.get_trials(deepcopy=False) if t.datetime_complete is not None]
        if ends:
            search_time = min(search_time, max(0.0, (max(ends) - started.when).total_seconds()))
    rows, counts = trial_table(ostudy, labels)
    history = [Trial.from_dict(r) for r in rows]

    feasible = sorted((r for r in history if r.feasible), key=lambda r: cast(float, r.value))  # a feasible trial has one
    best_trial = feasible[0] if feasible else None
    polish_from, seen = [], set()
    for r in feasible:
        key = tuple(round(r.params[k], 12) for k in labels)
        if key not in seen:
            seen.add(key)
            polish_from.append(r)
        if len(polish_from) >= s.polish:
            break
    starts = multistart.spread(problem.lower, problem.upper, s.multistart, s.spread, s.seed)
    x_polish = np.array([[r.params[k] for k in labels] for r in polish_from]).reshape(-1, len(labels))
    t1 = time.perf_counter()
    runs = multistart.solve_starts(study, np.vstack([starts, x_polish]) if len(x_polish) else starts, s.workers,
                                   problem)
    ipopt_time = time.perf_counter() - t1
    ms_runs, polish_runs = runs[:len(starts)], runs[len(starts):]
    polish_runs = [{**r, "trial": trial.number} for r, trial in zip(polish_runs, polish_from)]
    grid = grid_mod.dense_grid(problem, block.grid_points)
    sample = grid_mod.dense_sample(problem, seed=s.seed) if grid is None else None

    opt = cast(Optimum, core.optimum)  # a study with design variables has one
    core_run = {"x": [opt.design[k] for k in labels], "fun": opt.objective, "status": opt.solver.status,
                "success": opt.solver.success, "feasible": Evaluator(problem)([opt.design[k] for k in labels]).feasible,
                "x0": opt.solver.x0}
    best, candidates, agreement = compare(labels, core_run, ms_runs, polish_runs, best_trial, grid, sample)
    data = SearchSection(
        settings=s,
        storage=storage.display(spec, ctx.out), resume=Resume(**found, **reclaimed), trial_counts=TrialCounts(**counts),
        search_time=search_time, ipopt_time=ipopt_time, trials=history,
        multistart=[IpoptRun.from_dict(r) for r in ms_runs], polish=[IpoptRun.from_dict(r) for r in polish_runs],
        grid=DenseGrid.from_dict(grid) if grid is not None else None,
        sample=DenseSample.from_dict(sample) if sample is not None else None,
        best=best, candidates=candidates, agreement=agreement)
    better = adopt_best(problem, opt, best)
    markdown = report_section(study, data, labels)
    optima = {}
    for row in candidates:
        if row.objective is not None and np.isfinite(row.objective):
            optima[row.source] = (row.design, row.objective)
    fig = search_figure(
        {"numbers": [r.number for r in history], "values": [r.value for r in history],
         "feasible": [r.feasible for r in history], "params": [r.params for r in history]},
        grid, optima, best.objective, study.name)
    return StageResult(KEY, data=data, markdown=markdown, figures={"search.png": fig}, optimum=better)


def adopt_best(problem: Problem, optimum: Optimum, best: Best) -> Optimum | None:
    """The search's reported optimum when another IPOPT run beat the core's ``optimum`` (else None).

    The winner is re-solved in this process from its own design (the same
    optimum, now with a full solver record), so ``optimum`` keeps one layout
    whichever run found it; ``found_by`` names that run.
    """
    if best.source == BASELINE_RUN:
        return None
    labels = [v.label for v in problem.variables]
    res = solve_local(problem, x0=[best.design[k] for k in labels])
    if not (res.success and res.fun < optimum.objective):
        return None
    return optimum_section(problem, res, found_by=best.source)


def _design(labels: list[str], x: Iterable[float]) -> dict[str, float]:
    return {k: float(v) for k, v in zip(labels, x)}


def compare(labels: list[str], core_run: dict, ms_runs: list[dict], polish_runs: list[dict],
            best_trial: Trial | None, grid: dict | None, sample: dict | None = None
            ) -> tuple[Best, list[Candidate], Agreement]:
    """The reported optimum, the candidates side by side, and where they disagree.

    ``core_run``, ``ms_runs``, ``polish_runs``: IPOPT runs as dicts (x, fun, status, success, feasible[, trial]).
    """
    ipopt = [(BASELINE_RUN, core_run)] + [(f"IPOPT multistart {i + 1}", r) for i, r in enumerate(ms_runs)] \
        + [(f"IPOPT polish of trial {r['trial']}", r) for r in polish_runs]
    good = [(name, r) for name, r in ipopt if r["success"] and r["feasible"] and np.isfinite(r["fun"])]
    if not good:  # nothing converged to a feasible point: report the best any of them reached
        good = [(name, r) for name, r in ipopt if np.isfinite(r["fun"])] or ipopt[:1]
    best_name, best = min(good, key=lambda nr: nr[1]["fun"])
    if good[0][0] == ipopt[0][0] and good[0][1]["fun"] <= best["fun"] + AGREE * abs(best["fun"]):
        best_name, best = good[0]  # the core's optimum, unless another run beats it beyond the tolerance
    f_best = float(best["fun"])

    def rel(f: float) -> float:
        return (f - f_best) / abs(f_best) if f_best else f - f_best

    rows, issues = [], []

    def local_row(source: str, r: dict, extra: str = "") -> None:
        d = rel(r["fun"]) if np.isfinite(r["fun"]) else float("nan")
        ok = r["success"] and r["feasible"] and abs(d) <= AGREE
        rows.append(Candidate(source, "local", _design(labels, r["x"]), float(r["fun"]), d,
                              r["status"] + ("" if r["feasible"] else ", infeasible"), bool(ok), extra))
        if not ok:
            issues.append(f"{source} differs from the reported optimum by {d:+.3g} relative ({r['status']}{'' if r['feasible'] else ', infeasible'})")

    local_row(BASELINE_RUN, core_run)
    for group, runs in (("IPOPT multistart", ms_runs), ("IPOPT polish", polish_runs)):
        if not runs:
            continue
        fine = [r for r in runs if r["success"] and r["feasible"] and np.isfinite(r["fun"])]
        pick = min(fine or runs, key=lambda r: r["fun"] if np.isfinite(r["fun"]) else np.inf)
        reached = sum(abs(rel(r["fun"])) <= AGREE for r in fine)
        label = f"{group} (best of {len(runs)})" + (f", from trial {pick['trial']}" if "trial" in pick else "")
        local_row(label, pick, f"{reached} of {len(runs)} runs reach the optimum")

    def sampled_row(source: str, design: dict, f: float, status: str, note: str) -> None:
        d = rel(f)
        ok = d >= -AGREE
        rows.append(Candidate(source, "sampled", design, float(f), d, status, bool(ok), note))
        if not ok:
            issues.append(f"{source} is better than the reported optimum by {-d:.3g} relative: IPOPT missed a better design")

    if best_trial is not None:
        sampled_row(f"optuna best trial {best_trial.number}", best_trial.params, cast(float, best_trial.value), "COMPLETE",
                    "sampled")
    if grid is not None and "best" in grid:
        design = grid["best"]["design"]
        steps = [abs(design[k] - best["x"][i]) / st for i, (k, st) in enumerate(zip(labels, grid["step"]))]
        near = max(steps) <= 1.0 + 1e-9
        sampled_row(f"grid best ({grid['points_per_variable']} points per variable)", design, grid["best"]["objective"],
                    "feasible grid point",
                    f"{max(steps):.2g} grid steps from the optimum" + ("" if near else " (NOT within one step)"))
        if not near:
            rows[-1] = replace(rows[-1], agrees=False)
            issues.append(f"the grid's best point lies {max(steps):.3g} grid steps from the reported optimum's design")
    if sample is not None and "best" in sample:
        sampled_row(f"dense Sobol sample best ({sample['points']} points)", sample["best"]["design"],
                    sample["best"]["objective"], "feasible sample point", "sampled")
    return (Best(best_name, _design(labels, best["x"]), f_best, best["status"]), rows,
            Agreement(AGREE, not issues, issues, abs(rel(core_run["fun"])) <= AGREE))


# ---------------------------------------------------------------- report
def _fmt(v: float | None, digits: int = 6) -> str:
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "-"
    return f"{v:.{digits}g}"


def report_section(study: Study, data: SearchSection, labels: list[str]) -> str:
    unit = MEASURES[study.objective.measure].UNIT
    s, c, best = data.settings, data.trial_counts, data.best
    lines = ["## Global search", ""]
    lines.append(
        f"optuna `{s.sampler}` sampler, {c.complete} COMPLETE trials of {s.trials} asked"
        f" (seed {s.seed if s.seed is not None else 'none'}, {s.workers} worker process{'es' if s.workers > 1 else ''}, "
        f"storage `{data.storage}`); IPOPT from {s.multistart} {s.spread} starts "
        f"and polishing the {len(data.polish)} best trials.")
    lines.append("")
    parts = [f"{c.feasible} feasible"]
    for key, text in (("infeasible", "breaking a handling constraint"),
                      ("failed", "without an answer (no steady state or non-finite values; FAIL with the reason)"),
                      ("interrupted", "interrupted (FAIL, not counted; re-run with their parameters: "
                                      f"{c.reruns} completed)"),
                      ("surplus", "surplus (PRUNED, never evaluated: the count was reached)"),
                      ("running", "still RUNNING (other workers)")):
        if getattr(c, key):
            parts.append(f"{getattr(c, key)} {text}")
    lines.append("Trials: " + ", ".join(parts) + ".")
    if c.complete < s.trials:
        why = f"the timeout of {s.timeout:g} s" if s.timeout else "too many designs without an answer or the grid sampler's grid"
        lines += ["", f"The search stopped at {c.complete} of {s.trials} trials: {why} ended it (`--resume` continues it)."]
    resume = data.resume
    if resume.resumed:
        lines.append("")
        lines.append(f"Resumed a stored study of {resume.stored_trials} trials: {len(resume.marked_failed)} left RUNNING by the "
                     f"interrupted run marked FAIL, {len(resume.enqueued)} interrupted trials enqueued again with their parameters.")
    lines.append("")
    lines.append(f"**Reported optimum** ({best.source}): "
                 + ", ".join(f"{k} = {_fmt(v, 8)}" for k, v in best.design.items())
                 + f", objective {_fmt(best.objective, 10)} {unit}.")
    lines.append("")
    header = ["source"] + labels + [f"objective [{unit}]", "relative difference", "status", "agrees", "note"]
    lines.append("| " + " | ".join(header) + " |")
    lines.append("|" + "---|" * len(header))
    for row in data.candidates:
        lines.append("| " + " | ".join([row.source] + [_fmt(row.design.get(k), 8) for k in labels]
                                       + [_fmt(row.objective, 10), f"{row.relative_difference:+.2e}", row.status,
                                          "yes" if row.agrees else "**no**", row.note]) + " |")
    lines.append("")
    a = data.agreement
    lines.append(f"Local results (IPOPT) agree when within {a.tolerance:g} relative of the reported optimum; sampled "
                 "points (optuna trials, grid or sample points) cannot reach it exactly and agree when none is better than it by more "
                 f"than {a.tolerance:g} relative (and the grid's best point lies within one grid step of it).")
    lines.append("")
    if a.agree:
        what = "no IPOPT start, optuna trial or " + ("grid point" if data.grid is not None else "point of the dense Sobol sample")
        lines.append(f"**All agree**: {what} found a better design than the reported optimum (beyond {a.tolerance:g} relative).")
    else:
        lines.append("**They disagree beyond the tolerance:**")
        lines += [f"- {i}" for i in a.issues]
    if not a.core_is_best:
        lines.append("")
        lines.append("The core's optimum (IPOPT from the baseline) is **not** the best design found; use the reported optimum above.")
    ipopt_runs = [("multistart", i + 1, r) for i, r in enumerate(data.multistart)] + [("polish", r.trial, r) for r in data.polish]
    if ipopt_runs:
        lines += ["", "Every IPOPT run of the search:", ""]
        head = ["run", "start"] + labels + [f"objective [{unit}]", "status", "iterations", "feasible"]
        lines.append("| " + " | ".join(head) + " |")
        lines.append("|" + "---|" * len(head))
        for kind, k, r in ipopt_runs:
            start = ", ".join(_fmt(v, 4) for v in r.x0)
            lines.append("| " + " | ".join([f"{kind} {k}" if kind == "multistart" else f"polish of trial {k}", start]
                                           + [_fmt(v, 8) for v in r.x]
                                           + [_fmt(r.fun, 10), r.status, str(r.iterations), "yes" if r.feasible else "no"]) + " |")
    g = data.grid
    if g is not None:
        lines += ["", f"Dense grid: {g.points_per_variable} points per variable over the bounds, {g.n_feasible} feasible."]
    elif data.sample is not None:
        smp = data.sample
        lines += ["", f"No dense grid for {len(labels)} variables (it is drawn for one or two): instead a scrambled Sobol "
                      f"sample of {smp.points} designs over the bounds, {smp.n_feasible} feasible, evaluated in one vectorised call."]
    lines += ["", "![optuna trial history and dense grid](search.png)"]
    return "\n".join(lines)


def check(study: Study) -> list:
    """Semantic checks of this stage's block: [(dotted location, message)] (called by optim.pipeline)."""
    return validate(study.config)
