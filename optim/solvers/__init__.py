"""Local solvers. Each module defines ``solve(problem, x0, options) -> OptimizeResult``.

Adding a solver means adding a module and an entry in ``SOLVERS`` (name -> module). A solver is
imported when first asked for (``get_solver``): it builds on the problem graph (``optim.problem``),
which imports the typed results, which import ``OptimizeResult`` from here.
"""
from __future__ import annotations

import importlib
from dataclasses import asdict, dataclass, field
from types import ModuleType

__all__ = ["SOLVERS", "OptimizeResult", "get_solver"]


SOLVERS = {"ipopt": "optim.solvers._ipopt"}  # name -> module


@dataclass
class OptimizeResult:
    """Plain result, named like scipy.optimize's; the same names go into results.json."""

    name: str
    x: list
    fun: float
    status: str
    success: bool
    iterations: int
    wall_time: float
    message: str = ""
    x0: list = field(default_factory=list)
    active_bounds: list = field(default_factory=list)
    active_constraints: list = field(default_factory=list)
    evaluations: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return asdict(self)


def get_solver(name: str) -> ModuleType:
    """The solver module registered as ``name`` in ``SOLVERS``."""
    if name not in SOLVERS:
        raise KeyError(f"no solver '{name}' (solvers: {', '.join(SOLVERS)})")
    return importlib.import_module(SOLVERS[name])
