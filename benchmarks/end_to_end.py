"""End-to-end wall time of ``python -m optim.run STUDY`` in cold processes, imports included, with
where each second goes (medians of several runs; prints a Markdown table).

    python benchmarks/end_to_end.py [--repeats R] [STUDY ...]

Default: the main study (``studies/heavy_passenger_vehicle.yaml``, goal: at most 3 s cold on 2
cores) with and without figures, and the sweep study (``studies/heavy_passenger_vehicle_sweep.yaml``).

Two measurements per study, each in a fresh process and a fresh output folder:

- **wall**: ``python -m optim.run STUDY --out TMP`` timed from outside, interpreter start-up,
  imports, computing, figures and writing all included;
- **phases**: the same run through ``optim.cli.run_main`` inside a process that times each phase
  (``python benchmarks/end_to_end.py --phases STUDY OUT``): interpreter start-up (``python -c
  pass``), the imports a run makes, loading the study, the core (IPOPT optimum and
  comparisons), each stage, the report, the wait for the figures (drawn in another process while
  the stages compute, ``optim.reporting._figures``), the wait for report.html (written by a forked process
  while the last figures draw), and writing the files; wall and CPU time of each. The search's
  optuna trials run in a forked process beside the core: its row is the IPOPT multistart,
  polish and grid that follow them, in this process.

The studies' runs are made in turns, one of each per round (and the phases likewise): the machine's speed
drifts within minutes, and the rows are read against each other.

The main study's goal is relative too: at most ``RATIO_GOAL`` times a **bare import of its
dependencies**, measured in the same run, whole-process, interleaved with the study's runs (median of
each). The floor imports, in a fresh ``python -c`` process, every module outside the engine that a run
of the study had loaded at its end (``--modules``: numpy, casadi, scipy's submodules, cvxpy, optuna,
pydantic, the standard library, ...), plus matplotlib's pyplot, which the figure process imports,
and markdown-it and plotly, which report.html's process imports: what any run of the study must load
before it computes anything.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAIN = "studies/heavy_passenger_vehicle.yaml"
DEFAULT = (MAIN, MAIN + " --no-figures", "studies/heavy_passenger_vehicle_sweep.yaml")
GOAL = {MAIN: 3.0}  # s, cold, on 2 cores
RATIO_GOAL = {MAIN: 1.8}  # at most this many times the bare import of the study's dependencies
ENGINE = ("optim", "models", "benchmarks", "_record", "__main__", "end_to_end")
FIGURE_MODULES = ("matplotlib", "matplotlib.pyplot")  # imported by the figure process (optim.reporting._figures._warm)
PAGE_MODULES = ("markdown_it", "plotly.graph_objects")  # imported by report.html's forked process (optim.pipeline._web_report)


def _env():
    # bytecode cached as a user's interpreter caches it (the gitignored __pycache__ folders), also where
    # PYTHONDONTWRITEBYTECODE is set: the dependencies' bytecode is written when they are installed, the engine's
    # on its first run; without the cache every run compiles the engine's 250 modules again (0.3-0.4 s of CPU,
    # none of it in the import floor). The first run (the dependency listing) writes it.
    env = {**os.environ, "PYTHONPATH": str(ROOT), "TQDM_DISABLE": "1"}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def run_once(study: str) -> float:
    path, *flags = study.split()
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "optim.run", path, "--out", out, *flags], cwd=ROOT, env=_env(),
                              capture_output=True, text=True)
        wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"{study}: exit {proc.returncode}: {proc.stderr.strip().splitlines()[-1:]}")
    return wall


def phases_once(study: str) -> dict:
    path, *flags = study.split()
    with tempfile.TemporaryDirectory() as out:
        proc = subprocess.run([sys.executable, __file__, "--phases", path, out, *flags], cwd=ROOT, env=_env(),
                              capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{study} (phases): exit {proc.returncode}: {proc.stderr.strip().splitlines()[-3:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def dependencies(study: str) -> list[str]:
    """The modules outside the engine that a run of ``study`` has loaded at its end, in import order."""
    path, *flags = study.split()
    with tempfile.TemporaryDirectory() as out:
        proc = subprocess.run([sys.executable, __file__, "--modules", path, out, *flags], cwd=ROOT, env=_env(),
                              capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{study} (modules): exit {proc.returncode}: {proc.stderr.strip().splitlines()[-3:]}")
    mods = json.loads(proc.stdout.strip().splitlines()[-1])
    beside = (FIGURE_MODULES if "--no-figures" not in flags else ()) + PAGE_MODULES  # in the processes beside the run
    return mods + [m for m in beside if m not in mods]


_FLOOR = ("import importlib, sys\n"
          "for name in open(sys.argv[1]).read().split():\n"
          "    try:\n"
          "        importlib.import_module(name)\n"
          "    except Exception:\n"
          "        pass\n")


def floor_once(listing: str) -> float:
    """Wall time of a fresh process that only imports the modules listed in the file ``listing``."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", _FLOOR, listing], cwd=ROOT, env=_env(), check=True)
    return time.perf_counter() - start


def _modules(study: str, out: str, flags) -> None:
    """In this (fresh) process: run the study, then print the non-engine modules loaded (JSON)."""
    sys.path.insert(0, str(ROOT))
    import optim.cli

    rc = optim.cli.run_main([study, "--out", out, *flags])
    if rc:
        raise SystemExit(rc)
    print(json.dumps([m for m in list(sys.modules) if m.split(".")[0] not in ENGINE]))


def startup_once() -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    return time.perf_counter() - start


def _phases(study: str, out: str, flags) -> None:
    """In this (fresh) process: run the study through optim.cli.run_main, timing each phase; print JSON."""
    t0, c0 = time.perf_counter(), time.process_time()
    sys.path.insert(0, str(ROOT))
    import optim.cli  # noqa: F401
    from optim import pipeline, report  # what a run imports up front
    from optim.core import _optimize as optimize  # what a run imports up front

    times = {"imports": time.perf_counter() - t0}
    cpu = {"imports": time.process_time() - c0}

    def timed(name, fn):
        def wrapper(*a, **k):
            s, c = time.perf_counter(), time.process_time()
            try:
                return fn(*a, **k)
            finally:
                times[name] = times.get(name, 0.0) + time.perf_counter() - s
                cpu[name] = cpu.get(name, 0.0) + time.process_time() - c
        return wrapper

    pipeline.load_study = timed("load study", pipeline.load_study)
    pipeline.start = timed("search storage ready, its trials forked (they run beside the core)", pipeline.start)
    for name in ("baseline_of", "optimum_of", "with_spread", "derived"):
        setattr(optimize, name, timed("core (baseline, IPOPT optimum, objective spread, compare, scan)", getattr(optimize, name)))
    for stage in pipeline.STAGES:
        stage.module.run = timed(f"stage {stage.key}", stage.module.run)
    report.figures = timed("core figures (queued)", report.figures)
    report.build_report = timed("report text", report.build_report)
    pipeline.png = timed("wait for figures", pipeline.png)
    pipeline.atomic_write = timed("write files", pipeline.atomic_write)
    pipeline.write_json = timed("write files", pipeline.write_json)
    pipeline._Page.text = timed("wait for report.html (written by a forked process)", pipeline._Page.text)
    s, c = time.perf_counter(), time.process_time()
    rc = optim.cli.run_main([study, "--out", out, *flags])
    times["run (all of optim.cli.run_main)"] = time.perf_counter() - s
    cpu["run (all of optim.cli.run_main)"] = time.process_time() - c
    import resource  # the ended (reaped) child processes: figures, search trials, report.html

    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    times["other processes (figures, search trials, report.html), CPU beside the run"] = 0.0
    cpu["other processes (figures, search trials, report.html), CPU beside the run"] = kids.ru_utime + kids.ru_stime
    if rc:
        raise SystemExit(rc)
    print(json.dumps({"wall": times, "cpu": cpu}))


def _met(value, goal, unit) -> str:
    return "-" if goal is None else f"<= {goal:.1f}{unit}: {'met' if value <= goal else 'not met'}"


def _load():
    return os.getloadavg()[0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("studies", nargs="*", default=list(DEFAULT), help="study files (with flags: 'STUDY --no-figures')")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    load0 = _load()
    startup = statistics.median(startup_once() for _ in range(args.repeats))
    print(f"# End to end: cold `python -m optim.run`, median of {args.repeats} runs, the studies in turns")
    print()
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, "
          f"load average {load0:.2f} at the start")
    print()
    print("| study | wall, median [s] | min [s] | max [s] | goal | load |")
    print("|---|---|---|---|---|---|")
    # every study's runs (and the main study's import floor) in turns, round by round: the machine's speed drifts
    # within minutes, and the rows are read against each other (with figures and without, the floor)
    walls: dict = {study: [] for study in args.studies}
    floors: dict = {study: [] for study in args.studies if study in RATIO_GOAL}
    loads = {}
    with contextlib.ExitStack() as files:
        listings = {study: files.enter_context(tempfile.NamedTemporaryFile("w", suffix=".txt")) for study in floors}
        for study, listing in listings.items():
            listing.write("\n".join(dependencies(study)))
            listing.flush()
        for _ in range(args.repeats):
            for study in args.studies:
                walls[study].append(run_once(study))
                if study in listings:
                    floors[study].append(floor_once(listings[study].name))
                loads[study] = _load()
    ratios = {study: (statistics.median(walls[study]), statistics.median(f), min(f), max(f)) for study, f in floors.items()}
    runs: dict = {study: [] for study in args.studies}
    for _ in range(max(1, args.repeats // 2)):
        for study in args.studies:
            runs[study].append(phases_once(study))
    breakdowns = {study: {k: (statistics.median(r["wall"].get(k, 0.0) for r in rs),
                              statistics.median(r["cpu"].get(k, 0.0) for r in rs)) for k in rs[0]["wall"]}
                  for study, rs in runs.items()}
    for study in args.studies:
        w = walls[study]
        print(f"| `{study}` | {statistics.median(w):.2f} | {min(w):.2f} | {max(w):.2f} | "
              f"{_met(statistics.median(w), GOAL.get(study), ' s')} | {loads[study]:.2f} |")
    if ratios:
        print()
        print(f"Against the bare import of each study's dependencies, measured in turn with its runs (median of "
              f"{args.repeats} each, whole process):")
        print()
        print("| study | run [s] | import floor [s] (min-max) | ratio | goal |")
        print("|---|---|---|---|---|")
        for study, (wall, floor, lo, hi) in ratios.items():
            print(f"| `{study}` | {wall:.2f} | {floor:.2f} ({lo:.2f}-{hi:.2f}) | {wall / floor:.2f}x | "
                  f"{_met(wall / floor, RATIO_GOAL[study], 'x')} |")
    for study, ph in breakdowns.items():
        print()
        print(f"Where the seconds go, `{study}` (median of {max(1, args.repeats // 2)} runs in-process; CPU: "
              "this process's own, without the figure process, the better measure on a loaded machine):")
        print()
        print("| phase | wall [s] | CPU [s] |")
        print("|---|---|---|")
        print(f"| interpreter start-up (`python -c pass`) | {startup:.3f} | |")
        for k, (wall, cpu) in ph.items():
            print(f"| {k} | {wall:.3f} | {cpu:.3f} |")


if __name__ == "__main__":
    if sys.argv[1:2] in (["--phases"], ["--modules"]):  # a measured child process: prints its JSON, records nothing
        (_phases if sys.argv[1] == "--phases" else _modules)(sys.argv[2], sys.argv[3], sys.argv[4:])
        sys.exit(0)
    from _record import record

    record("end_to_end", main)  # prints, and writes the figures into docs/performance.md
