"""Local solvers. Each module defines ``solve(problem, x0, options) -> OptimizeResult``.

Adding a solver means adding a module and an entry in ``SOLVERS`` (name -> module). A solver is
imported when first asked for (``get_solver``): it builds on the problem graph (``optim.problem``),
which imports the typed results, which import ``OptimizeResult`` from here.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field, fields
from types import ModuleType

__all__ = ["SOLVERS", "ActiveBound", "ActiveConstraint", "OptimizeResult", "get_solver"]


SOLVERS = {"ipopt": "optim.solvers._ipopt"}  # name -> module


@dataclass(frozen=True)
class ActiveBound:
    """A design variable at one of its bounds at the solution."""

    variable: str  # its label
    side: str  # "lower" or "upper"
    bound: float  # the bound's value (SI)

    def to_dict(self) -> dict:
        return {"variable": self.variable, "side": self.side, "bound": self.bound}

    @classmethod
    def from_dict(cls, d: dict) -> ActiveBound:
        return cls(**d)


@dataclass(frozen=True)
class ActiveConstraint:
    """A constraint at one of its bounds at the solution: an element of a constraint (``element``, ``side``,
    ``bound``, all in the constraint's unit), or for the max-axle objective an axle whose wear is the worst
    (``axle``: its epigraph row ``t - W_i`` at 0). The fields a kind has not are left out of results.json."""

    constraint: str  # its label (max_axle_epigraph for the objective's epigraph rows)
    element: int | None = None  # the element of the full constraint (a speed, an axle, ...)
    axle: str | None = None
    side: str | None = None  # "lower" or "upper"
    bound: float | None = None
    value: float = 0.0  # the constraint's value there

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}

    @classmethod
    def from_dict(cls, d: dict) -> ActiveConstraint:
        return cls(**d)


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
    active_bounds: list[ActiveBound] = field(default_factory=list)
    active_constraints: list[ActiveConstraint] = field(default_factory=list)
    evaluations: dict = field(default_factory=dict)  # the solver's call counters, by its names

    def to_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["active_bounds"] = [a.to_dict() for a in self.active_bounds]
        out["active_constraints"] = [a.to_dict() for a in self.active_constraints]
        return out

    @classmethod
    def from_dict(cls, d: dict) -> OptimizeResult:
        """Read back from what ``to_dict`` (results.json) holds."""
        return cls(**{**d, "active_bounds": [ActiveBound.from_dict(a) for a in d.get("active_bounds", [])],
                      "active_constraints": [ActiveConstraint.from_dict(a) for a in d.get("active_constraints", [])]})


def get_solver(name: str) -> ModuleType:
    """The solver module registered as ``name`` in ``SOLVERS``."""
    if name not in SOLVERS:
        raise KeyError(f"no solver '{name}' (solvers: {', '.join(SOLVERS)})")
    return importlib.import_module(SOLVERS[name])
