"""Local solvers. Each module defines ``solve(problem, x0, options) -> OptimizeResult``.

Adding a solver means adding a module and an entry in ``SOLVERS``."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field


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


def get_solver(name: str):
    from optim.solvers import ipopt

    return {"ipopt": ipopt}[name]
