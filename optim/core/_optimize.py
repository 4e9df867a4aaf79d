"""The core of a study: baseline, IPOPT optimum, and what follows from the optimum (scan, compare).

Returns the typed results of ``optim.results`` (SI units), named as in results.json.
``solve(study)`` is the whole core; the pipeline calls its two halves (``optimum_of`` and
``derived``) around the search stage, so scan and compare follow the adopted optimum.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any, cast

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from optim.core import _life as life
from optim.core import _tread as tread
from optim.core._design import vehicle_at
from optim.core._evaluate import evaluate_design
from optim.core._sobol import scale, sobol
from optim.objectives import MEASURES, axle_output, every_axle_value
from optim.problem import build_problem, measured_sums, problem_of
from optim.results import (
    BeyondBounds,
    CompareRow,
    ConstraintRow,
    Evaluation,
    FirstTyres,
    ObjectiveSpec,
    Optimum,
    Scan,
    SolveResult,
)
from optim.runtime._caches import Caches
from optim.solvers import get_solver
from optim.variables import KINDS

if TYPE_CHECKING:
    from optim.problem import Problem
    from optim.schema import CompareSpec, SolverSpec
    from optim.solvers import OptimizeResult
    from optim.study import Study

SCAN_POINTS = 201


def design_dict(problem: Problem, x: np.ndarray | list[float]) -> dict:
    return {v.label: float(xi) for v, xi in zip(problem.variables, x)}


def optimum_section(problem: Problem, result: OptimizeResult, found_by: str | None = None, spread: bool = True) -> Optimum:
    """``optimum``: the baseline's fields at the optimal design, plus design, vehicle, solver.

    ``spread=False`` leaves ``objective_spread`` NaN, for ``with_spread`` to fill in later.
    """
    return Optimum(
        evaluation=Evaluation.from_dict(evaluate_design(problem, result.x)),
        design=design_dict(problem, result.x),
        design_baseline=design_dict(problem, problem.baseline),
        vehicle=vehicle_at(problem.study.vehicle, problem.variables, result.x),
        solver=result,
        objective_spread=objective_spread(problem) if spread else float("nan"),
        found_by=found_by,
        beyond_bounds=beyond_bounds(problem, result),
    )


def beyond_bounds(problem: Problem, result: OptimizeResult) -> BeyondBounds | None:
    """What lies past the bounds an optimum sits on (None if it sits on none, or did not succeed).

    Each bound the optimum is on moves out by its variable's range (a positive quantity's lower
    bound to at most half its value), the others and every constraint of the study stay, and
    IPOPT starts again from the optimum. The problem differs only in bounds, so it reuses the
    optimum's nlpsol. A better design out there means the study file's bound decides the answer.
    """

    if not result.success or not result.active_bounds:
        return None
    sides = {(a.variable, a.side) for a in result.active_bounds}
    variables = []
    for v in problem.variables:
        lo, hi = v.bounds
        width = hi - lo
        if (v.label, "lower") in sides:
            lo = max(lo - width, 0.5 * lo) if KINDS[v.kind].POSITIVE else lo - width
        if (v.label, "upper") in sides:  # a share's upper bound at most halfway to its limit (UPPER_LIMIT)
            top = getattr(KINDS[v.kind], "UPPER_LIMIT", None)
            hi = hi + width if top is None else min(hi + width, 0.5 * (hi + top))
        variables.append(dataclasses.replace(v, bounds=(lo, hi)))
    wide = build_problem(dataclasses.replace(problem.study, variables=tuple(variables)), problem.maneuver.kind,
                         problem.measure, problem.caches)
    found = solve_local(wide, result.x)
    f0 = wide.objective_at(wide.baseline)
    return BeyondBounds(
        bounds={v.label: [float(v.bounds[0]), float(v.bounds[1])] for v in variables},
        design=design_dict(wide, found.x),
        objective=float(found.fun),
        objective_change_percent=100.0 * (found.fun / f0 - 1) if f0 else 0.0,
        on_bound=[a.variable for a in found.active_bounds],
        status=found.status,
        success=bool(found.success),
    )


FLAT_TOL = 1e-9  # relative spread below which the objective counts as independent of the design


def objective_spread(problem: Problem, points: int = 64) -> float:
    """Relative range (max - min)/max of the objective over a Sobol sample of the bounds.

    Near zero means the objective does not depend on the design variables
    (e.g. a two-axle vehicle's wear on a fixed path does not depend on its
    wheelbase): then every design is optimal and the report says so.
    """
    return _spread(np.array(problem.objective_function().map(points)(_spread_sample(problem, points).T)).ravel())


def _spread_sample(problem: Problem, points: int = 64) -> np.ndarray:
    """The designs ``objective_spread`` evaluates (points x variables): a Sobol sample of the bounds."""
    return scale(sobol(len(problem.variables), points, seed=0), problem.lower, problem.upper)


def _spread(values: np.ndarray) -> float:
    """(max - min)/max of the finite objective values of ``objective_spread``'s sample (NaN: none positive)."""
    values = values[np.isfinite(values)]
    if values.size == 0 or values.max() <= 0:
        return float("nan")
    return float((values.max() - values.min()) / values.max())


def solve_local(problem: Problem, x0: ArrayLike | None = None, options: SolverSpec | None = None) -> OptimizeResult:
    return get_solver("ipopt").solve(problem, x0, options or problem.study.solver)


def scan(problem: Problem, x_opt: ArrayLike, index: int, points: int = SCAN_POINTS) -> Scan:
    """Objective along variable ``index`` over its bounds, the others held at ``x_opt``."""
    var = problem.variables[index]
    grid = np.linspace(*var.bounds, points)
    X = np.tile(np.asarray(x_opt, float), (points, 1))
    X[:, index] = grid
    f = problem.objective_function().map(points)
    values = np.array(f(X.T)).ravel()
    _, g, margin = (np.array(v, float) for v in problem.check_function().map(points)(X.T))
    feasible = np.asarray(problem.feasible(g, margin), bool).ravel()
    return Scan(variable=var.label, unit=KINDS[var.kind].UNIT, grid=grid.tolist(), objective=values.tolist(),
                feasible=feasible.tolist())


def scan_index(problem: Problem) -> int:
    """Variable to scan for the report: the first steer gain, else the first variable."""
    for i, v in enumerate(problem.variables):
        if v.kind == "steer":
            return i
    return 0


def compare_section(study: Study, starts: Sequence[ArrayLike | None] = (None,), caches: Caches | None = None) -> list[CompareRow]:
    """Optimum under each maneuver kind x objective measure, with per-axle wear change.

    Each row is IPOPT's best feasible result from ``starts`` (None: the baseline); the pipeline
    adds the search's optimum as a start when the search improved on the core's. ``caches``: the owner of
    the problems and solvers (``optim.runtime._caches``; None: one for these rows).
    """
    caches = caches if caches is not None else Caches()
    rows = []
    compare = cast("CompareSpec", study.compare)  # the pipeline asks for rows only where a study compares
    for kind in compare.kinds:
        first, base_outputs = None, None
        for j, measure in enumerate(compare.measures):
            problem = problem_of(study, kind=kind, measure=measure, caches=caches)
            result = _best(solve_local(problem, x0) for x0 in starts)
            # a row shows wear and handling only; they are the same expressions under every measure of a kind (one
            # model evaluation, optim.problem.Graph), so the kind's first problem evaluates them, and the baseline once;
            # its graph at the design gives every measure's objective too (kind_objectives), and their spreads at once
            if first is None:
                first, objectives = problem, kind_objectives(problem, compare.measures)
                spreads = [np.array(v).ravel() for v in objectives.map(64).call([_spread_sample(problem).T])]
            if base_outputs is None or not np.array_equal(problem.baseline, first.baseline):
                base_outputs = evaluate_design(first, problem.baseline, friction=False)
            base = _with_objective(base_outputs, objectives, j, problem.baseline)
            opt = _with_objective(evaluate_design(first, result.x, friction=False), objectives, j, result.x)
            change = [100.0 * (o - b) / b if b else 0.0 for o, b in zip(opt["axle_wear"], base["axle_wear"])]
            values = {k: _measure_values(study, measure, e) for k, e in (("baseline", base), ("optimum", opt))}
            rows.append(CompareRow(
                kind=kind,
                measure=measure,
                design=design_dict(problem, result.x),
                status=result.status,
                objective_spread=_spread(spreads[j]),
                objective_baseline=base["objective"],
                objective=opt["objective"],
                objective_change_percent=100.0 * (opt["objective"] - base["objective"]) / base["objective"],
                axle_wear_baseline=base["axle_wear"],
                axle_wear=opt["axle_wear"],
                axle_wear_change_percent=change,
                understeer_gradient=opt["handling"]["understeer_gradient"],
                understeer_gradient_baseline=base["handling"]["understeer_gradient"],
                axle_measure=axle_output(measure),
                axle_values_baseline=values["baseline"],
                axle_values=values["optimum"],
                axle_change_percent=[100.0 * (o - b) / b if b else 0.0 for o, b in zip(values["optimum"], values["baseline"])],
                first_tyres=_first_tyres(study, {"optimum": opt, "baseline": base}),
            ))
    return rows


def kind_objectives(problem: Problem, measures: Sequence[str]) -> ca.Function:
    """d -> each of ``measures``' objective under ``problem``'s maneuver kind, one output per measure.

    Each is what that measure's own problem's ``objective_function`` gives, the same operations on the same
    numbers (its graph's objective, ``optim.problem.Graph``, is this reduction of the same outputs), built on
    ``problem``'s graph at the design: one graph and one function for a kind's rows, not one per measure."""
    out = problem.outputs
    return ca.Function("objectives", [problem.d],
                       [MEASURES[m].value(measured_sums(m, out, problem.study.objective)) for m in measures])


def _with_objective(evaluation: dict[str, Any], objectives: ca.Function, j: int, d: ArrayLike) -> dict[str, Any]:
    """``evaluation`` of a design with the objective of measure ``j`` of ``objectives`` (``kind_objectives``)."""
    return {**evaluation, "objective": float(objectives.call([np.asarray(d, float)])[j])}


def _measure_values(study: Study, measure: str, evaluation: dict[str, Any]) -> list:
    """Each axle's speed-weighted sum under ``measure`` (``optim.objectives.every_axle_value``)."""
    return np.asarray(every_axle_value(measure, evaluation["axle_wear"], evaluation["axle_friction_work"],
                                       study.objective), float).tolist()


def _first_tyres(study: Study, evaluations: dict[str, dict[str, Any]]) -> dict[str, FirstTyres] | None:
    """With a ``wear`` block: per design, the first tyres to wear out and after how many km, the friction work per
    tyre taken as a rate per metre driven (the speeds sharing the distance as the speed weights do, as
    ``optim.analyses.wear`` does)."""
    block = study.block("wear") if study.block("route") is None else None
    if block is None:
        return None

    count = tread.geometry(block.tyres, study.vehicle)["count"]
    kg = tread.mass_per_tyre(block.tyres, study.vehicle)
    share = float(np.sum(study.objective.speed_weights))
    out = {}
    for name, e in evaluations.items():
        lives = life.axle_lives(study.vehicle.axle_names, np.asarray(e["axle_friction_work"], float) / share, count, kg,
                                block.abrasion.resolved())
        first = life.first_worn(lives)
        out[name] = FirstTyres(first.axle, first.tread_life_km)
    return out


def _best(results: Iterable[OptimizeResult]) -> OptimizeResult:
    """The first result unless a later successful one has a lower objective."""
    best = None
    for r in results:
        if best is None or (r.success and np.isfinite(r.fun) and (not best.success or r.fun < best.fun)):
            best = r
    return cast("OptimizeResult", best)  # one result at least


def baseline_of(study: Study, caches: Caches | None = None) -> SolveResult:
    """The study's input as resolved and its baseline design's evaluation (``caches``: as ``compare_section``'s)."""
    problem = problem_of(study, caches=caches)
    return SolveResult(
        study=study.name,
        description=study.description,
        vehicle=study.vehicle,
        maneuver=study.maneuver,
        objective_spec=ObjectiveSpec(
            measure=study.objective.measure,
            axles=[study.vehicle.axle_names[i] for i in study.objective.axles],
            speed_weights=list(study.objective.speed_weights),
            tyres=list(study.objective.tyres),  # per axle: the per-tyre and per-tread measures' divisors
            tread_mass=list(study.objective.tread_mass),  # per axle: usable tread of one tyre [kg]
        ),
        baseline=Evaluation.from_dict(evaluate_design(problem, problem.baseline)),
    )


def optimum_of(study: Study, spread: bool = True, caches: Caches | None = None) -> Optimum | None:
    """IPOPT from the baseline (None without design variables)."""
    if not study.variables:
        return None
    problem = problem_of(study, caches=caches)
    return optimum_section(problem, solve_local(problem), spread=spread)


def with_spread(study: Study, optimum: Optimum | None, caches: Caches | None = None) -> Optimum | None:
    """``optimum`` with its ``objective_spread`` (which ``optimum_of(study, spread=False)`` left out)."""
    if optimum is None:
        return None
    return dataclasses.replace(optimum, objective_spread=objective_spread(problem_of(study, caches=caches)))


def derived(study: Study, core: SolveResult, optimum: Optimum | None, improved: bool = False,
            compare: bool = True, caches: Caches | None = None) -> SolveResult:
    """The core with ``optimum`` and what depends on it: the scan through it, the constraints, compare.

    ``improved``: the optimum is better than IPOPT's from the baseline (the search found it), so
    compare also starts each of its kind x measure problems from it. ``compare=False`` leaves it out.
    """
    if optimum is None:
        return core
    caches = caches if caches is not None else Caches()
    problem = problem_of(study, caches=caches)
    x = optimum.solver.x
    return core.replace(
        optimum=optimum,
        scan=scan(problem, x, scan_index(problem)),
        constraints=[ConstraintRow(c.label, c.kind, c.lower, c.upper) for c in problem.constraints],
        compare=compare_section(study, (None, x) if improved else (None,), caches) if study.compare and compare else None,
    )


def solve(study: Study, caches: Caches | None = None) -> SolveResult:
    """The core of a study: baseline and, with a design block, IPOPT's optimum, scan and compare (on one
    owner's problems and solvers, ``optim.runtime._caches``: ``caches``, or one of its own)."""
    caches = caches if caches is not None else Caches()
    return derived(study, baseline_of(study, caches), optimum_of(study, caches=caches), caches=caches)
