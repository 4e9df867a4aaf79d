"""What a run and a search worker import before they work: the command line and the registry load no
stage's engine, figures or web code, and a spawned worker loads only what evaluates its trials.

Each check runs in a fresh interpreter and reads its ``sys.modules`` (the command line's, and a run's after
it, in one); a worker's is the module set of a process that unpickles what ``multiprocessing`` sends a
spawned worker (its entry point and arguments).
"""
from __future__ import annotations

import json
import pickle
import subprocess
import sys
from pathlib import Path

import pytest

from optim import pipeline
from optim.search import _multistart, _worker

STUDY = "studies/heavy_passenger_vehicle.yaml"
DRAWING = ("matplotlib", "plotly", "optim.web._figures")  # the figure process's (optim.reporting._plots loads matplotlib when it draws)
ENGINES = ("cvxpy", "optim.search._engine", "optim.search._stage", "optim.sweep._stage", "optim.routes._stage",
           "optim.routes._duty", "optim.analyses.bound._engine", "optim.analyses.tyres._engine",
           "optim.analyses.pareto._engine", "optim.analyses.sensitivity._engine", "optim.analyses.transient._engine",
           "optim.analyses.variants._stage", "optim.analyses.wear._engine", "optim.analyses.abrasion_validation._engine")
REPORTING = ("optim.report", "optim.web", "optim.pipeline", "markdown_it")
LISTING = "import json, sys\n{}\nprint(json.dumps(sorted(sys.modules)))\n"


def _modules(code: str, data: bytes = b"") -> set[str]:
    out = subprocess.run([sys.executable, "-c", LISTING.format(code)], input=data, capture_output=True, check=True)
    return set(json.loads(out.stdout))


@pytest.fixture(scope="module")
def command_line_then_run(tmp_path_factory) -> tuple[set[str], set[str], Path]:
    """One fresh interpreter: its modules after importing the command line (``python -m optim.run``: the command
    line and what it runs), then after running a study without sweep, search, sensitivity, Pareto, transient,
    route or validation blocks (the run folder)."""
    out = tmp_path_factory.mktemp("startup") / "run"
    study = {"study": "few_stages", "vehicle": {"preset": "light_commercial_vehicle"},
             "maneuver": {"kind": "step_steer", "steer_deg": 1.0, "speeds_kmh": [20, 60]}}
    code = ("import optim.cli, optim.pipeline\nprint(json.dumps(sorted(sys.modules)))\n"
            f"from optim import run\nrun({study!r}, {str(out)!r}, {{'progress': False, 'figures': False}})")
    first, after = subprocess.run([sys.executable, "-c", LISTING.format(code)], capture_output=True, check=True).stdout.splitlines()
    return set(json.loads(first)), set(json.loads(after)), out


def test_the_command_line_imports_no_stage_engine_and_nothing_that_draws(command_line_then_run):
    loaded = command_line_then_run[0]  # python -m optim.run: the command line and what it runs
    assert "optim.stages.registry" in loaded and "casadi" in loaded  # the registry and the core's own
    assert not loaded & {*DRAWING, *ENGINES}, sorted(loaded & {*DRAWING, *ENGINES})


def test_a_spawned_search_worker_imports_only_what_evaluates_its_trials():
    study = pipeline.load_study(STUDY)
    entries = {"optuna": (_worker.child_main, _worker.WorkerArgs(study, "search.journal", "search", "tpe", 1, 4)),
               "multistart": (_multistart._init, (study,))}
    for name, entry in entries.items():
        loaded = _modules("import pickle\npickle.loads(sys.stdin.buffer.read())", pickle.dumps(entry))
        assert "optim.problem" in loaded and "optim.stages.registry" in loaded, name  # its problem; the study's schema
        assert not loaded & {*DRAWING, *ENGINES, *REPORTING}, (name, sorted(loaded & {*DRAWING, *ENGINES, *REPORTING}))
    assert "optuna" not in loaded  # multistart: IPOPT only


def test_a_run_imports_only_the_stages_its_study_asks_for(command_line_then_run):
    """A study without sweep, search, sensitivity, Pareto, transient, route or validation blocks runs without
    importing those stages (the registry imports a stage when it applies)."""
    _, loaded, out = command_line_then_run
    assert "optim.stages._turning_circle" in loaded  # a stage without a block: it is asked whether it applies
    unasked = {f"optim.stages._{key}" for key in ("search", "sweep", "sensitivity", "pareto", "transient", "route",
                                                  "abrasion_validation", "variants", "bound")}
    assert not loaded & unasked, sorted(loaded & unasked)
    assert (out / "results.json").is_file()
