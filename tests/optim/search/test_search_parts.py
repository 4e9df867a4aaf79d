"""Pieces of the search: orphan reclaim on a hand-made study, worker liveness, starts, grid axes.

References: trial states written by hand into an in-memory optuna study; a
child process that has exited; the box bounds; n^k counting.
"""
from __future__ import annotations

import socket
import subprocess
import sys

import numpy as np
import optuna
import pytest
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState, create_trial

from optim.search import _storage as storage
from optim.search._multistart import spread
from optim.search._samplers import availability, grid_axes


def dead_worker() -> str:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return f"{socket.gethostname()}:{proc.pid}:1"


def test_worker_alive():
    assert storage.worker_alive(storage.worker_id()) is True
    assert storage.worker_alive(dead_worker()) is False
    assert storage.worker_alive("some-other-host:1:1") is None  # cannot tell: left alone
    assert storage.worker_alive(None) is None


def test_reclaim_reruns_interrupted_trials_once_and_keeps_the_rest():
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    store = optuna.storages.InMemoryStorage()
    study = optuna.create_study(storage=store)
    dist = {"s": FloatDistribution(0.0, 1.0)}

    def add(state, s, value=None, **attrs):
        study.add_trial(create_trial(state=state, params={"s": s}, distributions=dist, value=value, user_attrs=attrs))

    add(TrialState.COMPLETE, 0.1, 1.0, worker=storage.worker_id())           # 0 finished: untouched
    add(TrialState.FAIL, 0.2, failure_reason="no steady state at 100 km/h")  # 1 a design failure: not re-run
    add(TrialState.FAIL, 0.3)                                                 # 2 Ctrl-C: re-run
    add(TrialState.FAIL, 0.4)                                                 # 3 Ctrl-C, re-run before:
    add(TrialState.COMPLETE, 0.4, 2.0, rerun_of=3)                            # 4   its re-run
    # RUNNING trials: one of a dead worker (kill -9), one of a live one, one of another host
    for s, worker in ((0.5, dead_worker()), (0.6, storage.worker_id()), (0.7, "elsewhere:1:1")):
        study.enqueue_trial({"s": s})
        t = study.ask({"s": dist["s"]})
        t.set_user_attr("worker", worker)
    out = storage.reclaim(study, store, ["s"])
    assert out["marked_failed"] == [5]
    assert out["enqueued"] == [2, 5]
    trials = study.get_trials(deepcopy=False)
    assert trials[5].state == TrialState.FAIL and trials[5].user_attrs["interrupted"] is True
    assert [t.state for t in trials[6:8]] == [TrialState.RUNNING, TrialState.RUNNING]
    waiting = [t for t in trials if t.state == TrialState.WAITING]
    assert sorted((t.user_attrs["rerun_of"], t.system_attrs["fixed_params"]["s"]) for t in waiting) == [(2, 0.3), (5, 0.5)]
    assert storage.reclaim(study, store, ["s"])["enqueued"] == []  # a second resume does not enqueue them again
    assert trials[0].state == TrialState.COMPLETE and trials[0].value == 1.0


def test_untagged_running_trial_is_an_orphan_only_in_the_runs_own_journal():
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    store = optuna.storages.InMemoryStorage()
    study = optuna.create_study(storage=store)
    study.ask()  # killed between asking for the trial and tagging it: no worker, no params
    assert storage.reclaim(study, store, ["s"])["marked_failed"] == []  # a shared storage: might be a live worker
    assert storage.reclaim(study, store, ["s"], own=True) == {"marked_failed": [0], "enqueued": []}  # nothing to re-run


@pytest.mark.parametrize("method", ["sobol", "lhs"])
def test_spread_fills_the_box(method):
    lo, hi = np.array([0.3, 1.5, 1.3]), np.array([1.0, 2.5, 2.0])
    x = spread(lo, hi, 16, method, seed=1)
    assert x.shape == (16, 3) and np.all(x >= lo) and np.all(x <= hi)
    for j in range(3):  # every sixteenth of each axis holds exactly one start (both designs stratify)
        bins = np.floor((x[:, j] - lo[j]) / (hi[j] - lo[j]) * 16).astype(int)
        assert sorted(bins) == list(range(16))


@pytest.mark.parametrize("k,trials", [(1, 10), (2, 15), (2, 16), (3, 200)])
def test_grid_axes_outlast_the_trials(k, trials):
    axes = grid_axes({f"v{i}": (0.0, 1.0) for i in range(k)}, trials)
    n = len(axes["v0"])
    assert n**k >= trials + 1 and (n - 1) ** k < trials + 1
    assert axes["v0"][0] == 0.0 and axes["v0"][-1] == 1.0


def test_sampler_availability():
    assert availability("tpe") is None
    assert availability("cmaes") is None  # installed here (declared in pyproject)


def test_storage_display_hides_passwords_and_machine_paths(tmp_path):
    assert storage.display("postgresql+psycopg2://optim:secret@db:5432/optim", tmp_path) == "postgresql+psycopg2://optim:***@db:5432/optim"
    assert storage.display(str(tmp_path / "search" / "optuna.journal"), tmp_path) == "search/optuna.journal"


def test_dense_sample_of_a_three_variable_study():
    from pathlib import Path

    from optim.core._optimize import solve_local
    from optim.pipeline import load_study
    from optim.problem import build_problem
    from optim.search._grid import dense_sample

    root = Path(__file__).resolve().parents[3]
    problem = build_problem(load_study(root / "studies" / "heavy_passenger_vehicle_layout.yaml"))
    smp = dense_sample(problem, points=1024, seed=1)
    best = smp.best
    x = [best.design[v.label] for v in problem.variables]
    assert np.all(np.array(x) >= problem.lower) and np.all(np.array(x) <= problem.upper)
    assert float(problem.objective_function()(x)) == pytest.approx(best.objective, rel=1e-12)
    assert 0 < smp.n_feasible <= 1024
    assert best.objective >= solve_local(problem).fun * (1 - 1e-9)  # no sampled design beats IPOPT's


def test_a_better_search_optimum_replaces_the_cores(tmp_path):
    """When multistart or polish beats the core's IPOPT run, the search returns that optimum for the pipeline."""
    from models.presets import heavy_passenger_vehicle
    from optim.core._optimize import optimum_section, solve_local
    from optim.problem import build_problem
    from optim.schema import SolverSpec
    from optim.search._compare import adopt_best
    from optim.search._sections import Best
    from optim.study import Maneuver, Objective, Study, Variable

    v = heavy_passenger_vehicle()
    st = Study("t", "", v, Maneuver("fixed_path", (10.0, 20.0), None, 100.0), Objective("max_axle", (0, 1, 2, 3), (1.0, 1.0)),
               (Variable("steer", "front2", (0.3, 1.0)),))
    problem = build_problem(st)
    poor = solve_local(problem, x0=[0.35], options=SolverSpec(max_iter=1))  # a core run stopped far from the optimum
    good = solve_local(problem)
    assert good.fun < poor.fun
    best = Best("IPOPT multistart 3", {"steer[front2]": good.x[0]}, good.fun, good.status)
    better = adopt_best(problem, optimum_section(problem, poor), best)
    assert better.objective == pytest.approx(good.fun, rel=1e-9)
    assert better.found_by == "IPOPT multistart 3" and better.to_dict()["found_by"] == "IPOPT multistart 3"
    # the core's own optimum is kept when it is the reported one
    assert adopt_best(problem, optimum_section(problem, good), Best("IPOPT from the baseline", {}, good.fun, good.status)) is None


def test_the_spread_starts_and_the_grid_are_solved_while_the_forked_trials_finish(tmp_path, monkeypatch):
    """With the trials forked beside the core, the search solves what needs no trial (the spread starts, the
    grid) before it waits for them, and the polish after; the runs are those of every start solved in one call."""
    from optim.core._optimize import optimum_of
    from optim.pipeline import load_study
    from optim.problem import problem_of
    from optim.runtime._caches import Caches
    from optim.runtime._options import RunOptions
    from optim.search import _engine as engine
    from optim.search import _grid as grid_mod
    from optim.search import _multistart as multistart
    from optim.search._stage import start
    from tests.optim.search.test_search import write_study

    study = load_study(write_study(tmp_path, trials=20, multistart=3, polish=2))
    caches = Caches()
    problem = problem_of(study, caches=caches)
    optimum = optimum_of(study, caches=caches)
    events = []

    def logged(name, f):
        def call(*args, **kwargs):
            events.append(name)
            return f(*args, **kwargs)
        return call

    monkeypatch.setattr(engine, "collect", logged("collect", engine.collect))
    monkeypatch.setattr(multistart, "solve_starts", logged("solve", multistart.solve_starts))
    monkeypatch.setattr(grid_mod, "dense_grid", logged("grid", grid_mod.dense_grid))
    started = start(study, tmp_path / "out", RunOptions(workers=1, progress=False), caches=caches)
    assert started.process is not None  # forked beside
    data = engine.search(study, problem, started, optimum, None, "search/optuna.journal")
    assert events == ["solve", "grid", "collect", "solve"]
    assert len(data.multistart) == 3 and len(data.polish) == 2 and data.trial_counts.complete == 20
    starts = [r.x0 for r in data.multistart] + [r.x0 for r in data.polish]
    at_once = multistart.solve_starts(study, np.array(starts), 1, problem)
    assert [r.x for r in data.multistart + data.polish] == [r["x"] for r in at_once]
    assert [r.fun for r in data.multistart + data.polish] == [r["fun"] for r in at_once]
