"""The sweep's model: one casadi Function of a design, evaluated over arrays of designs.

``design_function(study)`` builds ``(d, value) -> y`` from the study's problem graph
(``optim.problem``: the designed vehicle fed to ``Problem.graph`` at the maneuver parameter
``value``, and the problem's constraint values): ``value`` is the maneuver kind's parameter, the
path radius [m] (``fixed_path``) or the steering input [rad] (``step_steer``); ``y`` stacks, for every speed of the maneuver, the
steering input, side slip, yaw rate, lateral acceleration, stability margin, yaw-rate gain and
per-axle wear, then the design's objective, understeer gradient, equivalent wheelbase and
constraint values. Common subexpressions are merged (``casadi.cse``). A row is feasible by the
problem's one test (``optim.problem.feasible``).

``SweepModel`` is the picklable description a worker needs (the serialised Function and the
layout of ``y``); ``SweepModel.rows(start, D)`` turns a block of designs into table columns,
one row per design x value x speed (design-major, speeds fastest).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from models import nonlinear
from models.maneuvers import KINDS as MANEUVER_KINDS
from optim.core._design import design_params
from optim.problem import Graph, checked_constraints, feasible, problem_of
from optim.sweep._columns import columns_source
from optim.sweep._compiled import CompiledFunction, compiler
from optim.sweep._outputs import PER_DESIGN, PER_SPEED, Layout
from optim.variables import KINDS

if TYPE_CHECKING:
    from collections.abc import Sequence

    from numpy.typing import ArrayLike

    from optim.study import Study

# why a row has no steady state (steady_state_reason; "" when it has one), checked in this order
REASONS = ("critical_speed", "no_solution", "fold", "wheel_lift", "friction")


def fast_schedule(study: Study, values: Sequence[float]) -> tuple[str, ...]:
    """The sweep's fast schedule at each speed (``models.nonlinear.graded_schedule``), graded by the
    speed's largest lateral acceleration over the sweep's values: V^2 over the smallest radius on a
    fixed path; "fast" at every speed under a fixed steering input (a_y unknown before the solve)."""
    m = study.maneuver
    if m.kind != "fixed_path":
        return tuple("fast" for _ in m.speeds)
    radius = min(abs(float(v)) for v in values)
    return tuple(nonlinear.graded_schedule(study.vehicle.tyre_setup(), V**2 / radius) for V in m.speeds)


def design_function(study: Study, schedule: str | tuple[str, ...] = "robust") -> tuple[ca.Function, Layout, np.ndarray, np.ndarray]:
    """``(d, value) -> y`` of the study, the layout of ``y`` (name -> (start, rows, cols)) and
    the constraint bounds (lower, upper) of ``Problem.g_bounds`` (the constraints as the problem scales them).

    ``schedule``: the saturating tyres' Newton schedule (``models.nonlinear.SCHEDULES``, or one per speed:
    ``fast_schedule``); another than the problem's own ("robust") builds the problem's graph again with it,
    the same outputs."""
    problem = problem_of(study)
    m = study.maneuver
    value = ca.SX.sym("value")
    p = design_params(study.vehicle, study.variables, problem.d)
    at = ca.DM(m.value).T if MANEUVER_KINDS[m.kind].STATIONS else value  # a route's stations carry their own curvature
    graph = problem.graph if schedule == "robust" else Graph.build(problem.study, problem.graph.kind, problem.measure,
                                                                   caches=problem.caches, schedule=schedule)
    out = graph(p, at, m.abrasion, m.distance)  # the problem's graph at the maneuver parameter ``value``
    pieces = {k: out[k] for k in PER_SPEED}
    pieces["wear"] = out["wear"]  # n_axles x n_speeds
    for k in PER_DESIGN:
        pieces[k] = out[k]
    # the problem's constraints at this value (friction use depends on the radius), with the problem's bounds
    cons = checked_constraints(study, out, p, problem.nominal)
    pieces["constraints"] = ca.vertcat(*[c.expr for c in cons]) if cons else ca.SX(0, 1)
    lower, upper = problem.g_bounds
    layout, flat, start = {}, [], 0
    for name, expr in pieces.items():
        expr = ca.SX(expr)
        layout[name] = (start, expr.size1(), expr.size2())
        flat.append(ca.vec(expr))  # column-major: element (i, k) at start + i + rows * k
        start += expr.numel()
    y = ca.cse(ca.vertcat(*flat))
    f = ca.Function("sweep_design", [problem.d, value], [y], ["d", "value"], ["y"])
    return f, layout, lower, upper


@dataclass
class SweepModel:
    """Everything a worker needs to evaluate chunks (plain, picklable)."""

    function: str  # casadi serialisation of design_function
    layout: Layout
    lower: np.ndarray
    upper: np.ndarray
    variables: list[str]  # labels, the design columns
    axles: list[str]
    speeds: list[float]  # m/s
    values: list[float]  # the maneuver kind's parameter (SI): radii [m] (fixed_path) or the steering input [rad] (step_steer)
    kind: str
    backend: str = "auto"
    fast_function: str = ""  # saturating tyres: design_function under the fast schedules (``fast_schedule``; optim.sweep._saturating)
    _eval: CompiledFunction | _MapEvaluator | None = field(default=None, repr=False, compare=False)

    @classmethod
    def from_study(cls, study: Study, values: Sequence[float] | None = None, backend: str = "auto",
                   fast: bool = False) -> SweepModel:
        """``fast``: with the fast schedule's design function too, where the tyres saturate."""
        f, layout, lower, upper = design_function(study)
        m = study.maneuver
        newton = not study.vehicle.tyre_setup().closed_form and not MANEUVER_KINDS[m.kind].STATIONS
        values = list(values or [0.0 if MANEUVER_KINDS[m.kind].STATIONS else m.value])
        return cls(f.serialize(), layout, lower, upper, [v.label for v in study.variables],
                   list(study.vehicle.axle_names), list(m.speeds), values, m.kind, backend,
                   design_function(study, fast_schedule(study, values))[0].serialize() if fast and newton else "")

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_eval"] = None
        return state

    @property
    def casadi_function(self) -> ca.Function:
        return ca.Function.deserialize(self.function)

    @property
    def value_column(self) -> str | None:
        kind = MANEUVER_KINDS[self.kind]
        return None if kind.STATIONS else kind.PARAMETER  # radius [m] or steer_input [rad]; a route's is per station

    def resolved_backend(self) -> str:
        if self.backend != "auto":
            return self.backend

        return "c" if compiler() else "casadi"

    def evaluator(self) -> CompiledFunction | _MapEvaluator:
        """Callable ``(D, V) -> Y`` (n x ny), built once per process."""
        if self._eval is None:
            f = self.casadi_function
            if self.resolved_backend() == "c":
                # the library of the stored sweep's column writer (optim.sweep._columns), which holds this loop too:
                # a sweep that stores its rows and evaluates designs (its best ones, the sensitivity stage) compiles
                # the model once, where gcc takes seconds (about 5 s of CPU for the sweep study's 14 000 operations)
                self._eval = CompiledFunction(f, source=columns_source(self, f), name=f"{f.name()}_columns")
            else:
                self._eval = _MapEvaluator(f)
        return self._eval

    def evaluate(self, D: ArrayLike, value: float) -> np.ndarray:
        """Y (n x ny) of designs D (n x n_variables) at one value (radius or steering input)."""
        Da = np.asarray(D, float)
        return self.evaluator()(Da, np.full(len(Da), float(value)))

    def objective(self, d: ArrayLike) -> float:
        """The design's objective [N m] as the sweep ranks it: the mean over the values (radii)."""
        s = self.layout["objective"][0]
        return float(np.mean([self.evaluate(np.atleast_2d(d), v)[0, s] for v in self.values]))

    def columns(self) -> list[str]:
        cols = ["design_index", *self.variables] + ([self.value_column] if self.value_column else []) + ["speed"]
        cols += [k for k in PER_SPEED if k in self.layout] + [f"wear_{a}" for a in self.axles]
        return cols + ["steady_state", "steady_state_reason", *PER_DESIGN, "feasible"]

    def units(self) -> dict:
        """Unit of each column (stored in the Parquet files' metadata under ``units``)."""

        units = {"design_index": "-", self.value_column: MANEUVER_KINDS[self.kind].UNIT, "speed": "m/s", "steer": "rad", "beta": "rad",
                 "yaw_rate": "rad/s", "lateral_acceleration": "m/s^2", "stability_margin": "N^2 m^2/rad^2",
                 "yaw_rate_gain": "1/s", "steady_state": "bool", "objective": "N m", "steady_state_reason": "-",
                 "friction_utilisation": "-", "residual": "-", "existence_margin": "-", "lift_margin": "-",
                 "understeer_gradient": "rad s^2/m", "equivalent_wheelbase": "m", "feasible": "bool"}
        units.update({f"wear_{a}": "N m" for a in self.axles})
        units.update({label: KINDS[label.split("[")[0]].UNIT for label in self.variables})
        return {c: units[c] for c in self.columns()}

    def rows(self, start: int, D: ArrayLike) -> dict[str, np.ndarray]:
        """Table columns of designs D (global indices start, start+1, ...): one row per design x value x speed."""
        Da = np.asarray(D, float)
        n, nv, ns = len(Da), len(self.values), len(self.speeds)
        Y = np.stack([self.evaluate(Da, v) for v in self.values], axis=1)  # n x nv x ny

        def per_speed(name: str, row: int = 0) -> np.ndarray:
            s, rows, _ = self.layout[name]
            return Y[:, :, s + row: s + row + rows * ns: rows].reshape(-1)  # elements (row, k), k = 0..ns-1

        def per_design(name: str) -> np.ndarray:
            s = self.layout[name][0]
            return np.repeat(Y[:, :, s], ns, axis=1).reshape(-1)

        out = {"design_index": np.repeat(np.arange(start, start + n, dtype=np.int64), nv * ns)}
        for j, label in enumerate(self.variables):
            out[label] = np.repeat(Da[:, j], nv * ns)
        if self.value_column:
            out[self.value_column] = np.tile(np.repeat(np.asarray(self.values, float), ns), n)
        out["speed"] = np.tile(np.asarray(self.speeds, float), n * nv)
        for name in PER_SPEED:
            if name in self.layout:
                out[name] = per_speed(name)
        for i, axle in enumerate(self.axles):
            out[f"wear_{axle}"] = per_speed("wear", i)
        margin = Y[:, :, slice(self.layout["stability_margin"][0], self.layout["stability_margin"][0] + ns)]
        failed = {  # n*nv*ns flags per reason (models.steady_state outputs; see optim.study.steady_state_problem)
            "critical_speed": ~(margin.reshape(-1) > 0),
            "no_solution": ~(out["residual"] <= 1e-9),
            "fold": ~(out["existence_margin"] > 0),
            "wheel_lift": ~(out["lift_margin"] > 0),
            "friction": ~(out["friction_utilisation"] <= 1.0),
        }
        reason = np.full(n * nv * ns, "", dtype=object)
        for name in reversed(REASONS):
            reason[failed[name]] = name
        out["steady_state"] = reason == ""
        out["steady_state_reason"] = reason.astype(str)
        margin = np.where(out["steady_state"].reshape(n, nv, ns), margin, -1.0)
        for name in PER_DESIGN:
            out[name] = per_design(name)
        s, ng, _ = self.layout["constraints"]
        g = Y[:, :, s:s + ng].reshape(-1, ng).T  # constraints x (design, value)
        ok = np.asarray(feasible(g, margin.reshape(-1, ns).T, self.lower, self.upper)).reshape(n, nv)  # the problem's one test
        out["feasible"] = np.repeat(ok, ns, axis=1).reshape(-1)
        return out


class _MapEvaluator:
    """casadi's own VM over a block: ``Function.map`` of the design function."""

    def __init__(self, f: ca.Function, mode: str = "serial", threads: int = 1) -> None:
        self.f, self.mode, self.threads = f, mode, threads
        self._maps: dict[int, ca.Function] = {}

    def __call__(self, D: np.ndarray, V: ArrayLike, threads: int | None = None) -> np.ndarray:
        n = len(D)
        if n not in self._maps:
            self._maps[n] = self.f.map(n, self.mode, self.threads) if self.mode == "thread" else self.f.map(n)
        return np.array(self._maps[n](D.T, np.asarray(V, float).reshape(1, -1))).T
