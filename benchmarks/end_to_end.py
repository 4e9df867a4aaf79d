"""End-to-end wall time of ``python -m optim.run STUDY`` in cold processes, imports included, with
where each second goes (medians of several runs; prints a Markdown table).

    python benchmarks/end_to_end.py [--repeats R] [STUDY ...]

Default: the main study (``studies/heavy_passenger_vehicle.yaml``, goal: at most 3 s cold on 2
cores) with and without figures, and the sweep study (``studies/heavy_passenger_vehicle_sweep.yaml``).

Two measurements per study, each in a fresh process and a fresh output folder:

- **wall**: ``python -m optim.run STUDY --out TMP`` timed from outside, interpreter start-up,
  imports, computing, figures and writing all included;
- **phases**: in the same rounds, the same run through ``optim.cli.run_main`` inside a process that times each phase
  (``python benchmarks/end_to_end.py --phases STUDY OUT``): interpreter start-up (``python -c
  pass``), the imports a run makes, loading the study, the core (IPOPT optimum and
  comparisons), each stage, the report, the wait for the figures (drawn in another process while
  the stages compute, ``optim.reporting._figures``), the wait for report.html (written by a forked process
  while the last figures draw), and writing the files; wall and CPU time of each. The search's
  optuna trials run in a forked process beside the core: its row is the IPOPT multistart,
  polish and grid that follow them, in this process. The same runs put the run's processes on one
  clock: when each is forked, when the figure process has matplotlib, when the run's own process has
  computed its stages, when each ends, and its CPU (each forked process stamps itself).

The studies' runs are made in turns, one of each per round (and the phases likewise): the machine's speed
drifts within minutes, and the rows are read against each other.

The main study's goal is relative too: at most ``RATIO_GOAL`` times a **bare import of its
dependencies**, measured in the same run, whole-process, interleaved with the study's runs (median of
each). The floor imports, in a fresh ``python -c`` process, every module outside the engine that the
processes of a run of the study had loaded at their ends (``--modules``: the run's own, then those of
the search's trials, the figure process and report.html's process; numpy, casadi, scipy's submodules,
cvxpy, optuna, pydantic, matplotlib, plotly's writer, markdown-it, the standard library, ...): what
a run of the study loads besides computing.

Beside the ratio it prints what bounds it on this machine: the CPU seconds of all the run's processes
(the figures, the trials and report.html included; the benchmark's reaped children) over the machine's
cores, and the CPU seconds of the run's own process (from the phases). No schedule of the same work
runs in less wall time than the larger of the two; that over the floor is the lowest ratio the
run's work allows here.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from optim.cli import single_threaded_blas  # noqa: E402 - the root importable first; optim.cli imports none of the engine

# One BLAS thread in every measured process, the floor's too, as the command line sets it before numpy is
# imported: the run's phases, listed in a process of this script, and the floor then import as the run does (a
# count the user set is kept, as the command keeps it).
single_threaded_blas()

MAIN = "studies/heavy_passenger_vehicle.yaml"
DEFAULT = (MAIN, MAIN + " --no-figures", "studies/heavy_passenger_vehicle_sweep.yaml")
GOAL = {MAIN: 3.0}  # s, cold, on 2 cores
RATIO_GOAL = {MAIN: 1.8}  # at most this many times the bare import of the study's dependencies
ENGINE = ("optim", "models", "benchmarks", "_record", "__main__", "end_to_end")
RUN = "run (all of optim.cli.run_main)"  # the phases' row of the whole run, imports aside
PROCESSES = ("run", "trials", "figures", "page")  # the run's processes, in the order the floor imports their modules


def _env():
    # bytecode cached as a user's interpreter caches it (the gitignored __pycache__ folders), also where
    # PYTHONDONTWRITEBYTECODE is set: the dependencies' bytecode is written when they are installed, the engine's
    # on its first run; without the cache every run compiles the engine's 250 modules again (0.3-0.4 s of CPU,
    # none of it in the import floor). The first run (the dependency listing) writes it.
    env = {**os.environ, "PYTHONPATH": str(ROOT), "TQDM_DISABLE": "1"}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def _children_cpu() -> float:
    """CPU seconds of this process's ended children and theirs (each run's processes are reaped within it)."""
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    return used.ru_utime + used.ru_stime


def run_once(study: str) -> tuple[float, float]:
    """(wall, CPU seconds of all its processes) of one ``python -m optim.run STUDY``."""
    path, *flags = study.split()
    with tempfile.TemporaryDirectory() as out:
        cpu, start = _children_cpu(), time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "optim.run", path, "--out", out, *flags], cwd=ROOT, env=_env(),
                              capture_output=True, text=True)
        wall, cpu = time.perf_counter() - start, _children_cpu() - cpu
    if proc.returncode != 0:
        raise SystemExit(f"{study}: exit {proc.returncode}: {proc.stderr.strip().splitlines()[-1:]}")
    return wall, cpu


def phases_once(study: str) -> dict:
    path, *flags = study.split()
    with tempfile.TemporaryDirectory() as out:
        proc = subprocess.run([sys.executable, __file__, "--phases", path, out, *flags], cwd=ROOT, env=_env(),
                              capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{study} (phases): exit {proc.returncode}: {proc.stderr.strip().splitlines()[-3:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def dependencies(study: str) -> list[str]:
    """The modules outside the engine that the processes of a run of ``study`` had loaded at their ends, in import
    order (the run's own first, then each other process's that it had not)."""
    path, *flags = study.split()
    with tempfile.TemporaryDirectory() as out:
        proc = subprocess.run([sys.executable, __file__, "--modules", path, out, *flags], cwd=ROOT, env=_env(),
                              capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{study} (modules): exit {proc.returncode}: {proc.stderr.strip().splitlines()[-3:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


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


def _loaded(where: str, process: str) -> None:
    """Write this process's non-engine modules to ``where`` (a file per process)."""
    with open(os.path.join(where, f"{process}-{os.getpid()}.json"), "w") as f:
        json.dump([m for m in list(sys.modules) if m.split(".")[0] not in ENGINE], f)


def _listing(module: ModuleType, name: str, where: str, process: str) -> None:
    """``module.name``, the entry point of a forked process, replaced by one that lists its modules when it returns."""
    entry = getattr(module, name)

    def listed(*args, **kwargs):
        entry(*args, **kwargs)
        _loaded(where, process)
    setattr(module, name, listed)


def _after_each_figure(then) -> None:
    """Call ``then()`` in the figure process after each figure it draws (``optim.reporting._figures._function`` gives
    the plot function it calls; the forked process inherits the wrapped one)."""
    from optim.reporting import _figures

    function = _figures._function

    def drawing(module: str, qualname: str):
        fn = function(module, qualname)

        def draw(*args, **kwargs):
            try:
                return fn(*args, **kwargs)
            finally:
                then()
        return draw
    _figures._function = drawing


def _modules(study: str, out: str, flags) -> None:
    """In this (fresh) process: run the study, then print the non-engine modules every process of the run had loaded
    at its end (JSON; see ``dependencies``)."""
    sys.path.insert(0, str(ROOT))
    import optim.cli
    from optim import pipeline
    from optim.search import _trials

    with tempfile.TemporaryDirectory() as where:
        _after_each_figure(lambda: _loaded(where, "figures"))  # the figure process's modules, listed after each figure
        _listing(_trials, "_forked_trials", where, "trials")
        _listing(pipeline, "_page_child", where, "page")
        rc = optim.cli.run_main([study, "--out", out, *flags])
        if rc:
            raise SystemExit(rc)
        _loaded(where, "run")
        seen: dict = {}  # an ordered set
        for process in PROCESSES:
            for path in sorted(Path(where).glob(f"{process}-*.json")):
                seen.update(dict.fromkeys(json.loads(Path(path).read_text())))
    print(json.dumps(list(seen)))


def _stamp(where: str, process: str, t0: float, **marks: float) -> None:
    """Record on the run's one clock (seconds since ``t0``, the measured process's start: ``time.perf_counter`` is the
    machine's monotonic clock, which every process of the run reads alike) this process's ``marks``, its CPU seconds
    so far and the time now as its end (a file per process in ``where``, rewritten at each stamp)."""
    path = Path(where) / f"{process}-{os.getpid()}.json"
    data = json.loads(path.read_text()) if path.exists() else {}
    data.update(marks)
    data.update(end=time.perf_counter() - t0, cpu=time.process_time())  # a forked process's CPU counts from its fork
    path.write_text(json.dumps(data))


FORKED = {"optuna-worker-0": "trials", "report-html": "page"}  # the run's forked processes by name (optim.search._trials,
# optim.pipeline._Page); the figure process is the pool's worker, stamped by its initializer and after each figure


def _clocked(where: str, t0: float) -> None:
    """Stamp the forked processes of the run about to start: the figure process when it is forked, when matplotlib is
    imported and after each figure; the search's trials and report.html's process when they start and end. Nothing is
    imported that the run would import later (the stamps would move its cost out of the run's phases)."""
    import multiprocessing.process

    from optim.reporting import _figures

    warm = _figures._warm

    def warmed() -> None:
        _stamp(where, "figures", t0, start=time.perf_counter() - t0)
        warm()
        _stamp(where, "figures", t0, ready=time.perf_counter() - t0)

    bootstrap = multiprocessing.process.BaseProcess._bootstrap  # runs in each forked child, around its target

    def stamped(self, *args, **kwargs):
        process = FORKED.get(self.name)
        if process is None:
            return bootstrap(self, *args, **kwargs)
        _stamp(where, process, t0, start=time.perf_counter() - t0)
        try:
            return bootstrap(self, *args, **kwargs)
        finally:
            _stamp(where, process, t0)

    _figures._warm = warmed
    _after_each_figure(lambda: _stamp(where, "figures", t0))
    multiprocessing.process.BaseProcess._bootstrap = stamped


def _clocks(where: str) -> dict:
    """The stamps of each of the run's forked processes (one of each kind: the first, by name)."""
    out: dict = {}
    for path in sorted(Path(where).glob("*.json")):
        out.setdefault(path.name.split("-")[0], json.loads(path.read_text()))
    return out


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
    from optim.stages.registry import ModuleStage  # what a run imports up front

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
    # each stage timed where the registry runs it: its module is imported when the run asks for it, as in a run not measured
    # (wrapping each module's run imported every stage's module, optuna's with the search's, outside the phases)
    stage_run = ModuleStage.run
    ModuleStage.run = lambda self, *a, **k: timed(f"stage {self.key}", stage_run)(self, *a, **k)
    report.figures = timed("core figures (queued)", report.figures)
    report.build_report = timed("report text", report.build_report)
    pipeline.png = timed("wait for figures", pipeline.png)
    pipeline.atomic_write = timed("write files", pipeline.atomic_write)
    pipeline.write_json = timed("write files", pipeline.write_json)
    pipeline._Page.text = timed("wait for report.html (written by a forked process)", pipeline._Page.text)
    clock = {}  # the run's own process on the one clock (``_stamp``); its forked processes stamp into ``where``

    def computed(fn):
        def wrapper(*a, **k):
            try:
                return fn(*a, **k)
            finally:
                clock["stages"] = time.perf_counter() - t0
        return wrapper

    pipeline.compute = computed(pipeline.compute)
    with tempfile.TemporaryDirectory() as where:
        _clocked(where, t0)
        s, c = time.perf_counter(), time.process_time()
        rc = optim.cli.run_main([study, "--out", out, *flags])
        times[RUN] = time.perf_counter() - s
        cpu[RUN] = time.process_time() - c
        clock.update(end=time.perf_counter() - t0, cpu=time.process_time() - c0)
        processes = {"run": {"start": 0.0, **clock}, **_clocks(where)}
    # the ended (reaped) child processes: figures, search trials, report.html
    times["other processes (figures, search trials, report.html), CPU beside the run"] = 0.0
    cpu["other processes (figures, search trials, report.html), CPU beside the run"] = _children_cpu()
    if rc:
        raise SystemExit(rc)
    print(json.dumps({"wall": times, "cpu": cpu, "processes": processes}))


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
    cpus: dict = {study: [] for study in args.studies}  # CPU seconds of all the run's processes
    floors: dict = {study: [] for study in args.studies if study in RATIO_GOAL}
    loads = {}
    with contextlib.ExitStack() as files:
        listings = {study: files.enter_context(tempfile.NamedTemporaryFile("w", suffix=".txt")) for study in floors}
        for study, listing in listings.items():
            listing.write("\n".join(dependencies(study)))
            listing.flush()
        runs: dict = {study: [] for study in args.studies}
        for _ in range(args.repeats):
            for study in args.studies:
                wall, cpu = run_once(study)
                walls[study].append(wall)
                cpus[study].append(cpu)
                if study in listings:
                    floors[study].append(floor_once(listings[study].name))
                runs[study].append(phases_once(study))  # in the same round: its own process's CPU bounds the ratio
                loads[study] = _load()
    breakdowns = {study: {k: (statistics.median(r["wall"].get(k, 0.0) for r in rs),
                              statistics.median(r["cpu"].get(k, 0.0) for r in rs)) for k in rs[0]["wall"]}
                  for study, rs in runs.items()}
    for study in args.studies:
        w = walls[study]
        print(f"| `{study}` | {statistics.median(w):.2f} | {min(w):.2f} | {max(w):.2f} | "
              f"{_met(statistics.median(w), GOAL.get(study), ' s')} | {loads[study]:.2f} |")
    if floors:
        cores = os.cpu_count() or 1
        print()
        print(f"Against the bare import of each study's dependencies, measured in turn with its runs (median of "
              f"{args.repeats} each, whole process). The bound: no schedule of the run's work on {cores} cores takes "
              f"less wall time than the larger of its CPU seconds in all its processes over {cores} and its own "
              "process's CPU seconds (from the phases below); over the floor, the lowest ratio that work allows here:")
        print()
        print(f"| study | run [s] | import floor [s] (min-max) | ratio | goal | CPU, all its processes [s] "
              f"| its own process's CPU [s] | bound on {cores} cores [s] | lowest ratio [x] "
              "| CPU to shed before the bound allows the goal, all its processes / its own [s] |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for study, f in floors.items():
            wall, floor, cpu = statistics.median(walls[study]), statistics.median(f), statistics.median(cpus[study])
            own = statistics.median(r["cpu"]["imports"] + r["cpu"][RUN] for r in runs[study])
            bound = max(cpu / cores, own)
            allowed = RATIO_GOAL[study] * floor  # the wall time the goal allows
            shed = f"{max(0.0, cpu - cores * allowed):.2f} / {max(0.0, own - allowed):.2f}"
            print(f"| `{study}` | {wall:.2f} | {floor:.2f} ({min(f):.2f}-{max(f):.2f}) | {wall / floor:.2f}x | "
                  f"{_met(wall / floor, RATIO_GOAL[study], 'x')} | {cpu:.2f} | {own:.2f} | {bound:.2f} | "
                  f"{bound / floor:.2f}x | {shed} |")
    for study, ph in breakdowns.items():
        print()
        print(f"Where the seconds go, `{study}` (median of {args.repeats} runs in-process, in turn with the others; CPU: "
              "this process's own, without the figure process, the better measure on a loaded machine):")
        print()
        print("| phase | wall [s] | CPU [s] |")
        print("|---|---|---|")
        print(f"| interpreter start-up (`python -c pass`) | {startup:.3f} | |")
        for k, (wall, cpu) in ph.items():
            print(f"| {k} | {wall:.3f} | {cpu:.3f} |")
        _print_clock(study, runs[study], args.repeats)


CLOCK = {  # the run's processes, as the clock table names them
    "run": "the run's own (imports, the study, the core and the stages, the report, the files)",
    "figures": "figures (forked first; ready: matplotlib imported; ends: its last figure drawn)",
    "trials": "the search's trials",
    "page": "report.html",
}


def _print_clock(study: str, rs: list, repeats: int) -> None:
    """Where the wall seconds go across the run's processes: each on the one clock of its phases runs (medians)."""
    def at(process: str, key: str) -> str:
        values = [r["processes"][process][key] for r in rs if key in r["processes"].get(process, {})]
        return f"{statistics.median(values):.3f}" if values else "-"

    print()
    print(f"The run's processes on one clock, `{study}` (the same runs, median of {repeats}; seconds from the start of "
          "the measured process, after its interpreter's start-up; stages: when the run's own process has computed "
          "every stage, the report, the files and the wait for the figures and report.html coming after):")
    print()
    print("| process | starts [s] | ready [s] | stages computed [s] | ends [s] | CPU [s] |")
    print("|---|---|---|---|---|---|")
    for process, name in CLOCK.items():
        if any(process in r["processes"] for r in rs):
            print(f"| {name} | {at(process, 'start')} | {at(process, 'ready')} | {at(process, 'stages')} | "
                  f"{at(process, 'end')} | {at(process, 'cpu')} |")


if __name__ == "__main__":
    if sys.argv[1:2] in (["--phases"], ["--modules"]):  # a measured child process: prints its JSON, records nothing
        (_phases if sys.argv[1] == "--phases" else _modules)(sys.argv[2], sys.argv[3], sys.argv[4:])
        sys.exit(0)
    from _record import record

    record("end_to_end", main)  # prints, and writes the figures into docs/performance.md
