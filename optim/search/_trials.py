"""The search's optuna trials: the storage made ready, the trials run (forked beside the core, in this
process or in spawned workers) and read back as typed rows and counts."""
from __future__ import annotations

import datetime
import multiprocessing as mp
import os
import time
from collections import Counter
from dataclasses import dataclass, fields, replace
from multiprocessing.process import BaseProcess
from pathlib import Path
from typing import TYPE_CHECKING

import optuna
from optuna.trial import FrozenTrial, TrialState

from optim.problem import FEASIBILITY_TOL
from optim.runtime._fingerprint import fingerprint
from optim.runtime._procs import spawn_without_main
from optim.runtime._progress import bar as progress_bar
from optim.search import _storage as storage
from optim.search import _worker as worker
from optim.search._sections import Resume, Settings, Trial, TrialCounts

if TYPE_CHECKING:
    from optim.problem import Problem
    from optim.study import Study

POLL = 0.5  # s, progress of several workers


def run_trials(args: worker.WorkerArgs, workers: int, problem: Problem | None = None) -> None:
    """One worker in this process, or ``workers`` processes (each with its own storage connection).

    With this process's ``problem`` and where ``fork`` exists, the workers are forked with it, as the
    single worker beside the core is (``start``): a worker then costs neither an interpreter's start-up,
    the engine's imports nor a build of the problem (about 1.5-2 s of CPU each), and evaluates the same
    functions. Otherwise they are spawned and build the problem from the pickled study.
    """
    if workers == 1:
        worker.run(args, 0, problem)
        return

    fork = problem is not None and "fork" in mp.get_all_start_methods()
    ctx = mp.get_context("fork") if fork else mp.get_context("spawn")
    quiet = replace(args, progress=False)  # this process shows the workers' progress
    procs = [ctx.Process(target=worker.child_main, args=(quiet, k, problem if fork else None), name=f"optuna-worker-{k}")
             for k in range(workers)]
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


def _feasible(t: FrozenTrial) -> bool:
    return t.state == TrialState.COMPLETE and all(v <= FEASIBILITY_TOL for v in t.constraints.values())


def _kind(t: FrozenTrial) -> str:
    """The ``TrialCounts`` field a trial counts in, besides ``complete`` and ``reruns``."""
    if t.state == TrialState.COMPLETE:
        return "feasible" if _feasible(t) else "infeasible"
    if t.state == TrialState.FAIL:
        return "failed" if "failure_reason" in t.user_attrs else "interrupted"
    return {TrialState.PRUNED: "surplus", TrialState.RUNNING: "running", TrialState.WAITING: "waiting"}[t.state]


def _row(t: FrozenTrial, labels: list[str]) -> Trial:
    ua, complete = t.user_attrs, t.state == TrialState.COMPLETE
    interrupted = t.state == TrialState.FAIL and "failure_reason" not in ua
    return Trial(number=t.number, state=t.state.name, params={k: t.params[k] for k in labels},
                 value=t.value if complete else float("nan"), feasible=_feasible(t),
                 max_violation=max(t.constraints.values(), default=0.0) if complete else None,
                 violated=ua.get("violated"), reason=ua.get("failure_reason") or ("interrupted" if interrupted else None),
                 rerun_of=ua.get("rerun_of"), worker=ua.get("worker"))


def trial_table(study: optuna.Study, labels: list[str]) -> tuple[list[Trial], TrialCounts]:
    """History for results.json (the trials that finished or failed) and the counts of each kind of trial."""
    trials = study.get_trials(deepcopy=False)
    counts = Counter(_kind(t) for t in trials)
    counts["complete"] = sum(t.state == TrialState.COMPLETE for t in trials)
    counts["reruns"] = sum("rerun_of" in t.user_attrs and t.state == TrialState.COMPLETE for t in trials)
    rows = [_row(t, labels) for t in trials
            if t.state in (TrialState.COMPLETE, TrialState.FAIL) and all(k in t.params for k in labels)]
    return rows, TrialCounts(**{f.name: counts[f.name] for f in fields(TrialCounts)})


@dataclass
class Started:
    """The storage made ready and the trials under way (``start``), before the stage itself runs."""

    settings: Settings
    spec: str
    resume: Resume  # what resuming found and reclaimed
    ostudy: optuna.Study
    args: worker.WorkerArgs
    t0: float  # time.perf_counter() at the start
    when: datetime.datetime  # the same, as the trials' clock
    default: bool  # the run's own journal (no --storage)
    process: BaseProcess | None = None  # the forked single worker (None: the trials run in ``collect``)

    def stop(self) -> None:
        """End the forked worker (the run failed before the stage collected it)."""
        if self.process is not None and self.process.is_alive():
            self.process.terminate()
            self.process.join()


def start(study: Study, problem: Problem, s: Settings, out: Path, storage_url: str | None, resume: bool, progress: bool,
          fork: bool = True) -> Started:
    """Ready the storage (``storage_url``, else the run folder's journal) and, with one worker and ``fork``,
    start the trials in a forked process.

    The trials need neither the core's optimum nor anything after it, so they run on the second
    core while this process computes the core (``optim.pipeline``); the same seeded sampler
    and designs give the same trials as in this process. The worker dies with the run
    (``optim.runtime._procs``); ``collect`` waits for it.
    """
    labels = [v.label for v in problem.variables]
    default = not storage_url
    spec = storage_url or str(storage.default_journal(out))
    fp = fingerprint(study)
    found = storage.prepare(spec, study.name, resume, default, fp)
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    store = storage.open_storage(spec)
    ostudy = optuna.create_study(study_name=study.name, storage=store, direction="minimize", load_if_exists=True)
    if not found["resumed"]:
        ostudy.set_user_attr("fingerprint", fp)
        ostudy.set_user_attr("sampler", s.sampler)
    reclaimed = storage.reclaim(ostudy, store, labels, own=default) if found["resumed"] else {"marked_failed": [], "enqueued": []}
    args = worker.WorkerArgs(study, spec, study.name, s.sampler, s.seed, s.trials, s.timeout, progress=progress)
    started = Started(s, spec, Resume(**found, **reclaimed), ostudy, args, time.perf_counter(), datetime.datetime.now(), default)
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


def _finish(started: Started, problem: Problem) -> None:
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
    run_trials(started.args, started.settings.workers, problem)


def collect(started: Started, problem: Problem) -> tuple[list[Trial], TrialCounts, float]:
    """Finish the trials: (the trials that finished or failed, the counts, the search's time [s])."""
    _finish(started, problem)
    search_time = time.perf_counter() - started.t0
    if started.process is not None:  # from the start to the last trial's end, not to this collection
        ends = [t.datetime_complete for t in started.ostudy.get_trials(deepcopy=False) if t.datetime_complete is not None]
        if ends:
            search_time = min(search_time, max(0.0, (max(ends) - started.when).total_seconds()))
    history, counts = trial_table(started.ostudy, [v.label for v in problem.variables])
    return history, counts, search_time
