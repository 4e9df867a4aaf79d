"""Optimisation, studies and reports of the tyre-wear engine (uses models/ for all physics).

The Python API::

    from optim import Caches, load_study, run, solve

    study = load_study("studies/heavy_passenger_vehicle.yaml")  # or a dict of the same keys
    result = solve(study)           # typed: result.optimum.design, .solver.status, .baseline.axle_wear, ...
    done = run(study, out="results/x", seed=1, workers=2)      # every stage, files written; a RunResult
    owner = Caches()                # runs given one owner share its graphs, problems and solvers
    for f in files:
        run(f, out=f"results/{f.stem}", caches=owner)

Names are imported on first use, so ``import optim.<module>`` stays light.
"""
from __future__ import annotations

import importlib
import sys

_API = {
    "load_study": "optim.pipeline",
    "Caches": "optim.runtime._caches",
    "solve": "optim.pipeline",
    "run": "optim.pipeline",
    "Study": "optim.study",
    "StudyError": "optim.inputs._errors",
    "RunOptions": "optim.runtime._options",
    "RunResult": "optim.results",
    "SolveResult": "optim.results",
    "Optimum": "optim.results",
    "Evaluation": "optim.results",
    "StageResult": "optim.results",
}
__all__ = list(_API)


def _exported(package: str, api: dict[str, str], name: str) -> object:
    """A package's re-exported ``name``, imported from its module (``api``: name -> module) on first use
    and then kept in the package, so a package's ``__getattr__`` runs once per name."""
    if name not in api:
        raise AttributeError(f"module {package!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(api[name]), name)
    setattr(sys.modules[package], name, value)
    return value


def __getattr__(name: str) -> object:
    return _exported(__name__, _API, name)
