"""Benchmark of the search stage's optuna trials (a script, not a test; prints Markdown tables).

    python benchmarks/optuna_search.py [--trials 200] [--repeats 3] [--seeds 5] [--limit 400] [STUDY.yaml ...]

Side by side in one run:

1. trials per second of one worker (the objective and bookkeeping of ``optim.search._worker``, TPE),
   and fsyncs per trial, on: the default journal file (``optim.search._storage``: every operation
   written and flushed, one fsync per finished trial), optuna's stock ``JournalFileBackend`` (an fsync
   per operation), SQLite and optuna's in-memory storage; medians of ``--repeats`` runs;
2. how many trials each sampler needs until its best feasible trial is within 0.1 % of the IPOPT
   optimum, median (and range) over ``--seeds`` seeds, on a 1-variable and a 3-variable study:
   TPE (univariate), multivariate TPE (the stage's ``tpe``), CMA-ES cold (the stage's ``cmaes``),
   CMA-ES warm-started at the IPOPT optimum (``x0`` the optimum, ``sigma0`` 5 % of the widest
   range), and random sampling as the floor.

A warm-started CMA-ES samples around the answer it is meant to check: it finds the optimum's
neighbourhood in a few trials by construction, so it says nothing about designs IPOPT missed.
The search stage's job is that check, so its default should be the best *cold* sampler.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import optuna  # noqa: E402
from optuna.trial import TrialState  # noqa: E402

from optim.core._optimize import solve_local  # noqa: E402
from optim.pipeline import load_study  # noqa: E402
from optim.problem import build_problem  # noqa: E402
from optim.search import _samplers as samplers  # noqa: E402
from optim.search import _worker as worker  # noqa: E402
from optim.search._storage import open_storage  # noqa: E402

DEFAULT_STUDIES = [ROOT / "studies" / "heavy_passenger_vehicle_search.yaml", ROOT / "studies" / "heavy_passenger_vehicle_layout.yaml"]
TARGET = 1e-3  # within 0.1 % of the IPOPT optimum


def stock_journal(path: str):
    from optuna.storages.journal import JournalFileBackend, JournalFileSymlinkLock, JournalStorage

    return JournalStorage(JournalFileBackend(path, lock_obj=JournalFileSymlinkLock(path)))


def trials_per_second(study_path: Path, kind: str, trials: int, seed: int) -> tuple[float, float]:
    """(trials/s, fsyncs per trial) of one worker on storage ``kind``."""
    study = load_study(study_path)
    problem = build_problem(study)
    synced = [0]
    real = os.fsync

    def counting(fd):
        synced[0] += 1
        real(fd)

    with tempfile.TemporaryDirectory() as tmp:
        journal = str(Path(tmp) / "optuna.journal")
        storage = {"journal": lambda: open_storage(journal), "journal-stock": lambda: stock_journal(journal),
                   "sqlite": lambda: open_storage(f"sqlite:///{Path(tmp) / 'optuna.db'}"),
                   "memory": optuna.storages.InMemoryStorage}[kind]()
        ostudy = optuna.create_study(study_name=study.name, storage=storage, direction="minimize",
                                     sampler=samplers.make("tpe", worker.space_of(problem), seed, trials))
        objective = worker._Objective(problem, trials)
        os.fsync = counting
        try:
            start = time.perf_counter()
            ostudy.optimize(objective, n_trials=trials, gc_after_trial=False)
            wall = time.perf_counter() - start
        finally:
            os.fsync = real
        assert len(ostudy.get_trials(states=(TrialState.COMPLETE,))) == trials
        if isinstance(storage, optuna.storages.RDBStorage):
            storage.engine.dispose()
    return trials / wall, synced[0] / trials


def make_sampler(name, problem, seed, limit, x_opt):
    space = worker.space_of(problem)
    if name == "TPE (univariate)":  # optuna 5 samples jointly unless told not to
        return optuna.samplers.TPESampler(seed=seed, multivariate=False)
    if name == "TPE (multivariate; stage tpe)":
        return samplers.make("tpe", space, seed, limit)
    if name == "CMA-ES cold (stage cmaes)":
        return samplers.make("cmaes", space, seed, limit)
    if name == "CMA-ES warm at the IPOPT optimum":
        widest = max(hi - lo for lo, hi in space.values())
        # CMA-ES needs its mean strictly inside the bounds: an optimum on a bound moves in by 1e-6 of the range
        x0 = {k: float(np.clip(x, lo + 1e-6 * (hi - lo), hi - 1e-6 * (hi - lo))) for (k, (lo, hi)), x in zip(space.items(), x_opt)}
        return optuna.samplers.CmaEsSampler(x0=x0, sigma0=0.05 * widest, seed=seed,
                                            warn_independent_sampling=False)
    if name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    raise KeyError(name)


SAMPLERS = ("TPE (univariate)", "TPE (multivariate; stage tpe)", "CMA-ES cold (stage cmaes)",
            "CMA-ES warm at the IPOPT optimum", "random")


def trials_to_target(problem, f_opt, x_opt, sampler: str, seed: int, limit: int) -> int | None:
    ostudy = optuna.create_study(direction="minimize", sampler=make_sampler(sampler, problem, seed, limit, x_opt))
    objective = worker._Objective(problem, limit)
    hit = {}

    def stop(st, frozen):
        feasible = frozen.state == TrialState.COMPLETE and all(v <= 0 for v in frozen.constraints.values())
        if feasible and frozen.value <= f_opt * (1 + TARGET):
            hit["n"] = frozen.number + 1
            st.stop()

    ostudy.optimize(objective, n_trials=limit, callbacks=[stop], gc_after_trial=False)
    return hit.get("n")


def main(argv=None) -> int:
    import warnings

    warnings.filterwarnings("ignore")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("studies", nargs="*", type=Path, default=DEFAULT_STUDIES)
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--limit", type=int, default=400, help="give up after this many trials")
    ap.add_argument("--skip-storage", action="store_true")
    args = ap.parse_args(argv)
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    print(f"# optuna search: storages and samplers (optuna {optuna.__version__})")
    print()
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.2f} at the start")
    if not args.skip_storage:
        first = args.studies[0]
        print()
        print(f"Storage: {args.trials} TPE trials of `{first.name}`, one worker, median of {args.repeats} runs")
        print()
        print("| storage | trials/s | ms/trial | fsyncs/trial | time against the default journal |")
        print("|---|---|---|---|---|")
        rates = {}
        for kind in ("journal", "journal-stock", "sqlite", "memory"):
            runs = [trials_per_second(first, kind, args.trials, seed) for seed in range(args.repeats)]
            rates[kind] = (statistics.median(r for r, _ in runs), statistics.median(f for _, f in runs))
        labels = {"journal": "journal file (default: one fsync per finished trial)",
                  "journal-stock": "journal file, optuna's stock backend (fsync per operation)",
                  "sqlite": "SQLite", "memory": "in memory (no durability)"}
        for kind, (r, f) in rates.items():
            print(f"| {labels[kind]} | {r:.0f} | {1e3 / r:.2f} | {f:.2f} | {rates['journal'][0] / r:.2f}x |")
    print()
    print(f"Trials until the best feasible trial is within {TARGET:.1%} of the IPOPT optimum: median over "
          f"{args.seeds} seeds (range; seeds that reached it within {args.limit} trials)")
    print()
    print("| study | variables | " + " | ".join(SAMPLERS) + " |")
    print("|---|---|" + "---|" * len(SAMPLERS))
    summary = {}
    for path in args.studies:
        study = load_study(path)
        problem = build_problem(study)
        opt = solve_local(problem)
        cells = []
        for name in SAMPLERS:
            hits = [trials_to_target(problem, opt.fun, opt.x, name, seed, args.limit) for seed in range(args.seeds)]
            vals = [h if h is not None else float("inf") for h in hits]
            reached = sum(h is not None for h in hits)
            summary[(path.name, name)] = (statistics.median(vals), reached)

            def show(n):
                return f"{n:g}" if np.isfinite(n) else f">{args.limit}"

            cells.append(f"{show(statistics.median(vals))} ({show(min(vals))}-{show(max(vals))}; {reached}/{len(hits)})")
        print(f"| `{path.name}` | {len(study.variables)} | " + " | ".join(cells) + " |")
    cold = [s for s in SAMPLERS if "warm" not in s and s != "random"]

    def score(name):  # seeds reached on every study, then the sum of median trials
        return (-sum(summary[(p.name, name)][1] for p in args.studies),
                sum(min(summary[(p.name, name)][0], args.limit * 10) for p in args.studies))

    best = min(cold, key=score)
    print()
    print(f"Best cold sampler on these studies: **{best}** (the search stage's default should be the best cold "
          "sampler: a warm start at the IPOPT optimum samples around the answer it is meant to check).")
    return 0


if __name__ == "__main__":
    from _record import record

    sys.exit(record("optuna_search", main))  # prints, and writes the figures into docs/performance.md
