"""The engine's public surface: what a user or a plug-in author imports or runs.

Every module of ``optim`` and ``models`` is declared public here or is private: a leading underscore
in its name or in the name of a package above it (as optuna's samplers and storages). A public package
declares what it re-exports in ``__all__`` and every name there resolves; every public module imports;
and what the README and docs/ name in a public package (``optim.search.SAMPLERS``) is there.
"""
from __future__ import annotations

import functools
import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PUBLIC = (
    "optim",  # the Python API (load_study, solve, run, Caches, Study, the typed results), re-exported lazily
    "optim.cli",  # the console script tyrewear
    "optim.run",  # python -m optim.run: run a study (a __main__ file only: optim.cli.run_main, never imported)
    "optim.report",  # report.md of a run (written by the run only)
    "optim.compare",  # python -m optim.compare: runs side by side
    "optim.paper",  # python -m optim.paper: the seed paper's studies
    "optim.docs",  # python -m optim.docs [--check]: the numbers quoted in the documents
    "optim.rundir",  # python -m optim.rundir: is a run folder complete
    "optim.web",  # the web pages of runs (package)
    "optim.web.report",  # python -m optim.web.report: report.html of a run folder
    "optim.schema",  # the study file's schema: CoreSpec and the field types a stage's block is written with
    "optim.study",  # the validated Study
    "optim.pipeline",  # the run of a study (what optim.load_study / solve / run call)
    "optim.problem",  # the problem graph every stage builds on (Graph, Problem, build_problem)
    "optim.solvers",  # the solver registry (SOLVERS, OptimizeResult, get_solver)
    "optim.stages",  # the stages' run context (RunContext, StageResult)
    "optim.stages.registry",  # the stage registry (STAGES, Stage, ModuleStage): where a plug-in registers
    "optim.results",  # the typed results (SolveResult, StageResult, Section ...), named as in results.json
    "optim.reporting",  # the report machinery the stages share (package; its modules are private)
    "optim.runtime",  # the run machinery (package; its modules are private)
    "optim.inputs",  # reading a study's files (package; its modules are private)
    "optim.core",  # the core analysis (package; its modules are private)
    "optim.metrics",  # constraint metrics (METRICS, Metric)
    "optim.objectives",  # objective measures (MEASURES, Measure)
    "optim.variables",  # design-variable kinds (KINDS, DesignVariable)
    "optim.search",  # the global search's samplers (SAMPLERS) and its block's checks
    "optim.routes",  # routes a vehicle drives (Route, build, Path, RouteError)
    "optim.sweep",  # the batch sweep (package; its modules are private)
    "optim.analyses",  # the analyses, one package per feature
    "optim.analyses.bound",  # the convex bound feature (package; its modules are private)
    "optim.analyses.sensitivity",  # the sensitivity feature (package; its modules are private)
    "optim.analyses.variants",  # the variants feature (package; its modules are private)
    "optim.analyses.pareto",  # the wear-against-handling feature (package; its modules are private)
    "optim.analyses.transient",  # the step-response feature (package; its modules are private)
    "optim.analyses.turning_circle",  # the turning-circle feature (package; its modules are private)
    "optim.analyses.wear",  # the tread-life feature (package; its modules are private)
    "optim.analyses.abrasion_validation",  # the validation against measured abrasion (package; its modules are private)
    "optim.analyses.tyres",  # linear against saturating tyres (package; its modules are private)
    "models",  # Vehicle, Axle, VehicleParams
    "models.vehicle",  # the vehicle description (Vehicle, Axle, VehicleParams, loads)
    "models.presets",  # the seed paper's preset vehicles from public data
    "models.single_track",  # the paper's linear N-axle single-track model
    "models.steady_state",  # the steady-state outputs as one casadi Function, any tyre model
    "models.nonlinear",  # steady states with saturating tyres (Newton, homotopy)
    "models.transient",  # the exact step response
    "models.handling",  # handling metrics (understeer gradient, equivalent wheelbase, yaw-rate gain)
    "models.kinematics",  # small-angle and exact kinematics of the steady state
    "models.axles",  # axles on their tyres: load transfer, the axle's force (TyreSetup)
    "models.roll",  # static roll and the rollover threshold
    "models.turning",  # low-speed geometry: turning circle, swept path
    "models.wear",  # the friction-work wear indices (seed Eqs. 5, 9-11)
    "models.route",  # wear along a route, station by station
    "models.route_wear",  # rubber loss and tread life from friction work
    "models.proving_ground",  # friction work of a car's wheels on a proving-ground lap
    "models.tyres",  # the tyre-model registry (MODELS, TyreModel, Linear, MagicFormula, parse)
    "models.tyres.data",  # the shipped .tir files (shipped(name))
    "models.maneuvers",  # the manoeuvre-kind registry (KINDS, ManeuverKind)
)
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


@functools.cache  # read once: the parametrisations below ask for it about 70 times at collection (1.8 s of CPU)
def _modules() -> dict[str, Path]:
    out = {}
    for pkg in ("optim", "models"):
        for path in (ROOT / pkg).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def _private(name: str) -> bool:
    return any(part.startswith("_") for part in name.split("."))


def test_every_module_is_public_or_private():
    neither = sorted(m for m in _modules() if m not in PUBLIC and not _private(m))
    assert not neither, "declare these public in PUBLIC or give them a leading underscore: " + ", ".join(neither)


def test_every_declared_public_module_exists():
    assert not [m for m in PUBLIC if m not in _modules()]


@pytest.mark.parametrize("name", [m for m in PUBLIC if m != "optim.run"])  # it would hide the function optim.run
def test_a_public_module_imports(name):
    importlib.import_module(name)


@pytest.mark.parametrize("name", [m for m in PUBLIC if _modules()[m].name == "__init__.py"])
def test_a_public_package_declares_what_it_exports(name):
    package = importlib.import_module(name)
    assert isinstance(package.__all__, list)
    missing = [n for n in package.__all__ if not hasattr(package, n)]
    assert not missing, f"{name}.__all__ names what it lacks: {missing}"


def _documented() -> dict[str, set[str]]:
    """Public module -> the names the documents give as ``module.Name`` (Name not a module)."""
    modules = _modules()
    out: dict[str, set[str]] = {}
    for doc in DOCUMENTS:
        for ref in re.findall(r"(?<![\w./])((?:optim|models)(?:\.\w+)+)", doc.read_text()):
            head, _, name = ref.rpartition(".")
            while head and head not in modules:
                head, _, name = head.rpartition(".")
            if head in PUBLIC and ref not in modules and not name.startswith("_") and not name.startswith("test_"):
                out.setdefault(head, set()).add(name)
    return out


def test_the_documents_name_what_the_public_modules_have():
    documented = _documented()
    assert "optim.search" in documented and "SAMPLERS" in documented["optim.search"]
    lacking = sorted(f"{m}.{n}" for m, names in documented.items() for n in names
                     if not hasattr(importlib.import_module(m), n))
    assert not lacking, "the documents name what is not there: " + ", ".join(lacking)


def test_a_documented_registry_name_is_reexported():
    documented = _documented()
    for name in ("optim.search", "optim.metrics", "optim.objectives", "optim.variables", "optim.solvers",
                 "models.tyres", "models.maneuvers"):
        package = importlib.import_module(name)
        for attr in documented.get(name, ()):
            assert attr in package.__all__, f"{name}.{attr}: named in the documents, not in __all__"
