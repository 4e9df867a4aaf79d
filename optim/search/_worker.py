"""One optuna worker: runs trials on a shared storage until the study has its count.

A worker is a process (``run`` in the main process, or in child processes
for ``--workers N``). Where the platform forks (Linux), the children are
forked from the run with its problem already built (``child_main``'s
``problem``); elsewhere they are ``spawn``-ed, get the validated ``Study`` by
pickle (so a study built in code is searched too) and build the problem
themselves, so nothing casadi crosses a process boundary.

Counting: the study is done when it holds ``trials`` COMPLETE trials. Before
a trial evaluates its design it claims a slot: if the COMPLETE trials plus
the earlier trials still RUNNING on live workers already fill the count it
waits (one of them may yet fail) or, once the count is reached, ends as
PRUNED (user attribute ``surplus``, never evaluated) and stops its worker. So
several workers on one storage end with exactly ``trials`` COMPLETE.

A design without a steady state, or with non-finite values, ends FAIL with
its ``failure_reason`` (user attribute) and the search goes on; such trials
do not count towards ``trials``. A worker stops early when the failures
alone exceed ``trials`` (the bounds hold almost no valid design).

Test hooks: the environment variable ``OPTIM_SEARCH_TRIAL_DELAY`` [s] makes
every trial sleep that long, so a test can kill a run in the middle of one;
``OPTIM_SEARCH_TRIAL_HOLD`` (a count) makes a trial begun once that many are
complete wait until its process is killed, so a kill -9 always finds trials
running, however loaded the machine.
"""
from __future__ import annotations

import os
import signal
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import optuna
from optuna.trial import FrozenTrial, TrialState

from optim.problem import build_problem
from optim.runtime._procs import die_with_parent
from optim.runtime._progress import bar as progress_bar
from optim.search import _samplers as samplers
from optim.search import _storage as storage
from optim.search._evaluate import Evaluator

if TYPE_CHECKING:
    from optim.problem import Problem
    from optim.study import Study

WAIT = 0.01  # s between looks at the storage while earlier trials hold the last slots
PATIENCE = 120.0  # s without a newly COMPLETE trial after which a waiting worker gives up its trial


@dataclass
class WorkerArgs:
    study: Study  # the validated optim.study.Study (pickled to spawned workers)

    storage: str  # journal path or URL
    study_name: str
    sampler: str
    seed: int | None
    trials: int
    timeout: float | None = None
    progress: bool = False  # tqdm bar (the single in-process worker)


def space_of(problem: Problem) -> dict:
    return {v.label: tuple(v.bounds) for v in problem.variables}


class _Objective:
    def __init__(self, problem: Problem, trials: int, timeout: float | None = None) -> None:
        self.evaluator = Evaluator(problem)
        self.space = space_of(problem)
        self.trials = trials
        self.worker = storage.worker_id()
        self.delay = float(os.environ.get("OPTIM_SEARCH_TRIAL_DELAY", "0") or 0)
        self.hold = int(os.environ.get("OPTIM_SEARCH_TRIAL_HOLD", "0") or 0)
        self.deadline = time.monotonic() + timeout if timeout else None

    def claim(self, study: optuna.Study, trial: optuna.Trial) -> bool:
        """Wait for a free slot; False once the count is reached (the trial is surplus).

        Gives up (False) after the run's timeout, or when the count has not
        moved for ``PATIENCE`` s (the slots are held by trials of a dead
        worker on another host; its own ``--resume`` re-runs them).
        """
        last, since = None, time.monotonic()
        while True:
            complete, earlier = 0, 0
            for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.RUNNING)):
                if t.state == TrialState.COMPLETE:
                    complete += 1
                elif t.number < trial.number and storage.holds_budget(t):
                    earlier += 1
            if complete >= self.trials:
                return False
            if complete + earlier < self.trials:
                return True
            now = time.monotonic()
            if complete != last:
                last, since = complete, now
            if now - since > PATIENCE or (self.deadline is not None and now > self.deadline):
                return False
            time.sleep(WAIT)

    def __call__(self, trial: optuna.Trial) -> float:
        trial.set_user_attr("worker", self.worker)
        if not self.claim(trial.study, trial):
            trial.set_user_attr("surplus", True)
            trial.study.stop()
            raise optuna.TrialPruned("the study already has its trials")
        x = [trial.suggest_float(name, lo, hi) for name, (lo, hi) in self.space.items()]
        if self.delay:
            time.sleep(self.delay)
        if self.hold and len(trial.study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))) >= self.hold:
            while True:  # the test hook: held until the process is killed
                time.sleep(1)
        res = self.evaluator(x)
        if res.reason is not None:
            trial.set_user_attr("failure_reason", res.reason)
            return float("nan")  # optuna: FAIL
        worst = max(range(len(res.violations)), key=res.violations.__getitem__, default=None)
        violation = res.violations[worst] if worst is not None else 0.0
        trial.set_constraint("max_violation", violation)  # optuna: feasible when <= 0
        if violation > 0:
            trial.set_user_attr("violated", self.evaluator.labels[cast(int, worst)])  # a violation: some constraint
        return res.value


def _stop_when_done(trials: int) -> Callable[[optuna.Study, FrozenTrial], None]:
    def callback(study: optuna.Study, frozen: FrozenTrial) -> None:
        done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.FAIL))
        complete = sum(t.state == TrialState.COMPLETE for t in done)
        failed = sum("failure_reason" in t.user_attrs for t in done)
        if complete >= trials or failed > trials:
            study.stop()
    return callback


def open_study(args: WorkerArgs, worker_index: int = 0, problem: Problem | None = None) -> tuple[optuna.Study, Problem]:
    problem = problem or build_problem(args.study)
    seed = None if args.seed is None else args.seed + worker_index
    sampler = samplers.make(args.sampler, space_of(problem), seed, args.trials)
    study = optuna.load_study(study_name=args.study_name, storage=storage.open_storage(args.storage), sampler=sampler)
    return study, problem


def run(args: WorkerArgs, worker_index: int = 0, problem: Problem | None = None) -> None:
    """Run trials until the study holds ``args.trials`` COMPLETE trials (or the timeout)."""
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    warnings.filterwarnings("ignore", message="Constraints have been set, but CmaEsSampler")  # documented in samplers
    study, problem = open_study(args, worker_index, problem)
    objective = _Objective(problem, args.trials, args.timeout)
    callbacks = [_stop_when_done(args.trials)]
    bar = None
    if args.progress:

        done = len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))
        bar = progress_bar(total=args.trials, initial=min(done, args.trials), desc="optuna trials", unit="trial", leave=False)

        def tick(study: optuna.Study, frozen: FrozenTrial) -> None:
            if frozen.state == TrialState.COMPLETE:
                bar.update(1)
        callbacks.append(tick)
    if _complete(study) < args.trials:
        try:
            study.optimize(objective, n_trials=None, timeout=args.timeout, callbacks=callbacks, gc_after_trial=False)
        finally:
            if bar is not None:
                bar.close()


def _complete(study: optuna.Study) -> int:
    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))


def child_main(args: WorkerArgs, worker_index: int, problem: Problem | None = None) -> None:
    """Entry point of a worker process (spawned, or forked with the parent's ``problem``)."""
    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and ends its workers
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    run(args, worker_index, problem)
