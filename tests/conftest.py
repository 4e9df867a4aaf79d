"""Make the project root importable when pytest is run as ``pytest`` (``python -m pytest``
from the root already puts it on sys.path), keep BLAS to one thread per process, and share the
session's expensive run folders.

``main_run``, ``sweep_run`` and ``paper_run`` are run once per test session, also under pytest-xdist:
the first worker to ask runs it under a file lock, the others wait for it and read its folder. Tests
only read them (copy one to change it)."""
import fcntl
import os
import sys
from pathlib import Path

import pytest

# Bytecode is cached (in the gitignored __pycache__ folders) also where PYTHONDONTWRITEBYTECODE is set:
# without the cache each xdist worker parses, assertion-rewrites and compiles every test module, and
# each subprocess a test starts compiles the engine, on every run (half of a worker's collection time).
sys.dont_write_bytecode = False
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)

ROOT = str(Path(__file__).resolve().parents[1])
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

# The suite runs one process per core (pytest-xdist) as a run does: one BLAS thread per process, as the command
# line sets it (on a loaded machine OpenBLAS's spinning threads made a 2x2 matrix exponential 17x slower). Set
# before numpy is imported; subprocesses inherit it.
from optim.cli import single_threaded_blas  # noqa: E402 - after the root is importable, before numpy

single_threaded_blas()

# Slowest modules first (measured: --durations=0 summed per file), so the two workers end together:
# with --dist loadgroup and --no-loadscope-reorder (pyproject) pytest-xdist hands out whole groups (modules,
# SAME_WORKER below) in collection order, and a slow module collected late would run alone while the other
# worker idles.
# web/test_report.py early: it makes the shared runs (below) that test_browser.py and test_run.py read; test_search.py
# (no shared run) on the other worker meanwhile, so test_browser.py (with test_hostile_report.py the longest group)
# starts on runs already made instead of waiting for them.
SLOW_FIRST = ("optim/web/test_report.py", "optim/search/test_search.py", "optim/web/test_browser.py", "optim/sweep/test_dask.py",
              "optim/test_fuzz.py", "optim/inputs/test_limits.py", "optim/test_stage_sections.py", "optim/test_sensitivity.py",
              "optim/test_rundir.py", "optim/test_api.py", "optim/reporting/test_figures.py", "optim/test_kinematics_study.py",
              "optim/test_spawned_workers.py", "optim/test_variants.py", "optim/routes/test_route_stage.py",
              "optim/test_rundir_concurrency.py", "optim/test_wear_measures.py",
              "optim/core/test_steering_lock.py", "optim/analyses/turning_circle/test_stage.py",
              "optim/test_cli.py", "optim/test_roll_stage.py", "optim/web/test_dashboard.py", "optim/sweep/test_resume.py",
              "optim/solvers/test_ipopt_reuse.py", "optim/test_bad_inputs.py", "optim/test_links.py", "optim/sweep/test_stage.py",
              "optim/test_stages_bound_pareto.py",
              "optim/test_paper.py", "optim/analyses/transient/test_stage.py", "optim/sweep/test_reduce.py",
              "optim/test_problem.py", "optim/routes/test_route_kind.py", "models/test_nonlinear.py", "optim/test_run.py",
              "optim/test_stage_registry.py", "optim/runtime/test_fingerprint.py", "models/test_kinematics.py", "test_imports.py",
              "optim/test_tyre_inputs.py")
# Modules that share a per-process resource run on one worker (one xdist group), so it starts once:
# Chromium for the browser tests, a PostgreSQL server for the storage tests. Every other module is its own group.
SAME_WORKER = {"optim/web/test_hostile_report.py": "optim/web/test_browser.py",
               "optim/search/test_secrets.py": "optim/search/test_search.py"}
TESTS = Path(__file__).resolve().parent


def _module(item) -> str:
    try:
        return Path(str(item.fspath)).resolve().relative_to(TESTS).as_posix()
    except ValueError:  # a test outside tests/
        return str(item.fspath)


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(SLOW_FIRST)}
    items.sort(key=lambda item: rank.get(_module(item), len(rank)))  # stable: a module's tests keep their order
    for item in items:  # --dist loadgroup (pyproject): a group's tests go to one worker, in this order
        module = _module(item)
        item.add_marker(pytest.mark.xdist_group(SAME_WORKER.get(module, module)))


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    """An xdist worker ends here, once its results have gone to the controller: the interpreter's own
    finalisation (every module, casadi's and optuna's objects, the heap of 800 tests) took 2-3 s of wall time
    at the end of every run, while the controller waited for it. Session fixtures (Chromium, PostgreSQL,
    Dask) have been torn down before this hook."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(0)


def _study(tmp, name, **changes):
    """A shipped study with some keys changed (smaller budgets, same blocks), written into ``tmp``."""
    import yaml

    spec = yaml.safe_load((Path(ROOT) / "studies" / f"{name}.yaml").read_text())
    for dotted, value in changes.items():
        block, key = dotted.split(".")
        spec[block][key] = value
    path = tmp / f"{Path(name).name}.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def _shared_run(tmp_path_factory, name, options, **changes) -> Path:
    from optim import run

    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # shared by the test run's workers
    tmp = base / f"shared-{Path(name).name}"
    tmp.mkdir(exist_ok=True)
    with open(tmp / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        out = tmp / "run"
        if not (out / "results.json").is_file():
            run(_study(tmp, name, **changes), out, options)
    return out


@pytest.fixture(scope="session")
def main_run(tmp_path_factory):
    """The main study (search, bound, pareto, compare, tyres) with fewer trials, figures on."""
    return _shared_run(tmp_path_factory, "heavy_passenger_vehicle", {"seed": 1, "progress": False},
                       **{"search.trials": 20, "search.multistart": 2, "search.polish": 1, "pareto.trials": 40})


@pytest.fixture(scope="session")
def sweep_run(tmp_path_factory):
    """The sweep study (heat maps, tornado, Sobol) on a smaller sample: three chunks of designs, feasible and
    infeasible ones, and the Sobol indices of every parameter (what the pages read; their size is not tested).
    On casadi's virtual machine: its 3000 rows take it 0.1 s, where gcc takes about 10 s of CPU to compile the
    model on a machine whose cache does not hold it yet (the compiled route has tests of its own, tests/optim/sweep)."""
    return _shared_run(tmp_path_factory, "heavy_passenger_vehicle_sweep", {"workers": 0, "progress": False},
                       **{"sweep.points": 600, "sweep.chunk_size": 200, "sweep.backend": "casadi",
                          "sensitivity.sobol": {"samples": 8, "seed": 1, "bounds_percent": 15}})


@pytest.fixture(scope="session")
def paper_run(tmp_path_factory):
    """The seed paper's Fig. 3 study: a verdict (variants block), at three speeds and two CG positions."""
    return _shared_run(tmp_path_factory, "paper/fig3", {"progress": False}, **{
        "maneuver.speeds_kmh": [20, 60, 100],
        "variants.sensitivity": {"modify": {"name": "cg_shift", "value": 0.0}, "values": [0.0, 0.1], "label": "CG moved forward [m]"}})


@pytest.fixture(scope="session")
def postgres_url():
    """A throwaway PostgreSQL server (tests/services/postgres.sh) for this process's storage tests: its URL.
    Skips with the reason where no server can be started."""
    import subprocess

    script = TESTS / "services" / "postgres.sh"
    proc = subprocess.run(["bash", str(script), "start"], capture_output=True, text=True, timeout=900)
    if proc.returncode != 0:
        pytest.skip(f"no PostgreSQL server: {(proc.stderr or proc.stdout).strip().splitlines()[-1:]}")
    info = dict(line.split("=", 1) for line in proc.stdout.split() if "=" in line)
    try:
        yield info["URL"]
    finally:
        subprocess.run(["bash", str(script), "stop", info["DIR"]], capture_output=True, timeout=60)
