"""What a run builds once and reuses, in one object its owner holds: problem graphs, problems, IPOPT solvers.

``Caches`` has four bounded stores, each keyed by content (never by object identity):

- ``graphs``: ``optim.problem.Graph`` by ``optim.problem.graph_key`` (the study's structure: axles,
  speeds, objective, constraints, tyres, kind, measure), shared by studies that differ only in numbers;
- ``problems``: ``optim.problem.Problem`` by the study's content, kind and measure
  (``optim.problem.problem_of``), shared by the stages of a run;
- ``solvers``: IPOPT's ``nlpsol`` by the NLP's structure and the solver options
  (``optim.solvers._ipopt``), shared by every problem of one structure and every start;
- ``stations``: a route's Newton-solved station functions (``optim.routes._newton.route_function``,
  ``optim.routes._lock.steer_function``) by tyre setup, axle count, station count and derivatives, each
  holding its station solve (a casadi Callback with its memo of designs and its warm start), shared by
  the route stage's problems and its bound.

The pipeline (``optim.pipeline.run``) makes one per run unless it is given one, and passes it down:
to the core (``optim.core._optimize``), to each stage (``RunContext.caches``) and, through each problem it
builds (``Problem.caches``), to the graph and the solver. A process that runs many studies keeps one
and passes it to every run to reuse what they share: the paper's runner does, and so may a notebook
(``optim.run(study, caches=owner)``). Forked workers inherit their parent's. There is no
module-level cache: two owners share nothing. A process of a pool keeps what its tasks reuse in one
state object its initializer makes (``optim.sweep._worker.WorkerState``,
``optim.search._multistart.StartWorker``), keyed by content too; ``tests/test_module_state.py``
keeps every other module-level container, memo and global to an allow-list with its reason.
"""
from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import Any


@dataclass
class Store:
    """Built values by key, at most ``limit`` of them (then emptied: a long-lived process builds many)."""

    limit: int
    items: dict = field(default_factory=dict)

    def get(self, key: Hashable, build: Callable[[], Any]) -> Any:  # noqa: ANN401 - a graph, a problem or an nlpsol
        """The value stored under ``key``, built by ``build()`` the first time; an unhashable key: built, not stored."""
        try:
            hit = self.items.get(key)
        except TypeError:  # an unhashable part (a user's object in the study): built without sharing
            return build()
        if hit is None:
            if len(self.items) >= self.limit:
                self.items.clear()
            hit = self.items[key] = build()
        return hit

    def clear(self) -> None:
        self.items.clear()

    def __len__(self) -> int:
        return len(self.items)


@dataclass
class Caches:
    """The owner of a run's graphs, problems, solvers and route station functions (see the module's docstring)."""

    graphs: Store = field(default_factory=lambda: Store(256))
    problems: Store = field(default_factory=lambda: Store(64))
    solvers: Store = field(default_factory=lambda: Store(64))
    stations: Store = field(default_factory=lambda: Store(64))

    def clear(self) -> None:
        """Forget everything built: the next use builds afresh."""
        for store in (self.graphs, self.problems, self.solvers, self.stations):
            store.clear()
