"""IPOPT through casadi ``nlpsol`` with exact gradients and Hessian.

Never raises on solver trouble: a failed or aborted run comes back as an
``OptimizeResult`` with ``success=False`` and IPOPT's status.
"""
from __future__ import annotations

import time
from typing import TYPE_CHECKING, NamedTuple, cast

import casadi as ca
import numpy as np

from optim.problem import nlp_key, nlp_parameters, parametric_nlp
from optim.schema import SolverSpec
from optim.solvers import ActiveBound, ActiveConstraint, OptimizeResult

if TYPE_CHECKING:
    from optim.problem import ParametricNlp, Problem

ACTIVE_TOL = 1e-6  # relative to the bound's magnitude (at least 1)


def _nlp(problem: Problem, options: SolverSpec) -> _Entry:
    """The problem's ``_Entry`` (nlpsol, bounds, parameters): one nlpsol per problem structure and options, shared.

    The nlpsol solves the problem's ``optim.problem.parametric_nlp``, its numbers fed as parameters
    (``nlp_parameters``), so the problems that differ only in numbers (compare rows, variants, tyre
    models, other studies of one structure in a process) and every start share it: building it is
    most of a solve's time (70-100 % at 500 speeds). The nlpsols are the problem's owner's
    (``Problem.caches.solvers``, ``optim.runtime._caches``); the problem keeps its bounds and parameters.
    """
    okey = (options.max_iter, options.tol, options.timeout_s)
    mine = problem.__dict__.setdefault("_solvers", {})
    if okey not in mine:
        solver = problem.caches.solvers.get((nlp_key(problem), okey), lambda: _build(parametric_nlp(problem), options))
        cons = problem.nlp_constraints  # implied rows dropped; with saturating tyres the steady-state equations
        lbg = np.concatenate([np.full(c.expr.numel(), c.lower) for c in cons]) if cons else np.zeros(0)
        ubg = np.concatenate([np.full(c.expr.numel(), c.upper) for c in cons]) if cons else np.zeros(0)
        free = problem.nlp_t.numel() + _states(problem).numel()  # epigraph and steady states: unbounded
        mine[okey] = _Entry(solver, lbg, ubg, nlp_parameters(problem),
                            np.concatenate([problem.lower, np.full(free, -np.inf)]),
                            np.concatenate([problem.upper, np.full(free, np.inf)]),
                            _states(problem).numel(), [c.expr.numel() for c in cons])
    return mine[okey]


class _Entry(NamedTuple):
    """What a problem's solves share: the nlpsol, its constraint and variable bounds, the parameters."""

    solver: ca.Function
    lbg: np.ndarray
    ubg: np.ndarray
    p: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    nz: int  # steady states among the variables
    sizes: list  # rows of each NLP constraint


def clear_solvers(problem: Problem) -> None:
    """Forget ``problem``'s nlpsols and those its owner shares (``problem.caches``): its next solve builds afresh."""
    problem.caches.solvers.clear()
    problem.__dict__.pop("_solvers", None)


def _states(problem: Problem) -> ca.SX:
    z = getattr(problem, "nlp_z", None)
    return z if z is not None else ca.SX(0, 1)


def _build(nlp: ParametricNlp, options: SolverSpec) -> ca.Function:
    opts = {
        "ipopt.print_level": 0,
        "print_time": False,
        "ipopt.sb": "yes",
        "ipopt.max_iter": options.max_iter,
        "ipopt.tol": options.tol,
        "ipopt.max_wall_time": options.timeout_s,  # a solve past it ends as Maximum_WallTime_Exceeded (success false)
        "ipopt.constr_viol_tol": 1e-9,  # handling limits are scaled to order 1: hold them to 1e-9 relative
        "ipopt.hessian_approximation": "exact",
    }
    g = ca.vertcat(*nlp.g) if nlp.g else ca.SX(0, 1)
    return ca.nlpsol("wear_nlp", "ipopt", {"x": nlp.x, "p": nlp.p, "f": nlp.f, "g": g}, opts)


def _t_start(problem: Problem, d0: np.ndarray) -> np.ndarray:
    if not problem.nlp_t.numel():
        return np.zeros(0)
    return np.array([problem.objective_at(d0)])


def solve(problem: Problem, x0: list[float] | np.ndarray | None = None, options: SolverSpec | None = None) -> OptimizeResult:
    """IPOPT from ``x0`` (default: the problem's start) with the study's ``solver`` block (default: its defaults)."""
    options = options or SolverSpec()
    d0 = np.asarray(problem.x0 if x0 is None else x0, float)
    start = time.perf_counter()
    try:
        e = _nlp(problem, options)
        z0 = np.array(cast("ca.Function", problem.z_start)(d0)).ravel() if e.nz else np.zeros(0)  # steady states: a start

        sol = e.solver(x0=np.concatenate([d0, _t_start(problem, d0), z0]), p=e.p, lbx=e.lbx, ubx=e.ubx, lbg=e.lbg, ubg=e.ubg)
        stats = e.solver.stats()
    except RuntimeError as exc:  # e.g. NaN at the start point: a reported failure
        return OptimizeResult("ipopt", d0.tolist(), float("nan"), "error", False, 0,
                              time.perf_counter() - start, str(exc).splitlines()[-1], d0.tolist())
    wall = time.perf_counter() - start
    nd = len(problem.lower)
    x = np.array(sol["x"]).ravel()[:nd]
    fun = problem.objective_at(x)
    g = np.array(sol["g"]).ravel()
    status = stats.get("return_status", "unknown")
    return OptimizeResult(
        name="ipopt",
        x=x.tolist(),
        fun=fun,
        status=status,
        success=bool(stats.get("success", False)),
        iterations=int(stats.get("iter_count", 0)),
        wall_time=wall,
        message=status.replace("_", " ").lower(),
        x0=d0.tolist(),
        active_bounds=_active_bounds(problem, x),
        active_constraints=_active_constraints(problem, g, e),
        evaluations={k.removeprefix("n_call_"): int(v) for k, v in stats.items() if k.startswith("n_call_nlp")},
    )


def _near(value: float, bound: float) -> bool:
    return np.isfinite(bound) and abs(value - bound) <= ACTIVE_TOL * max(1.0, abs(bound))


def _active_bounds(problem: Problem, x: np.ndarray) -> list[ActiveBound]:
    out = []
    for var, xi, lo, hi in zip(problem.variables, x, problem.lower, problem.upper):
        if _near(xi, lo):
            out.append(ActiveBound(var.label, "lower", float(lo)))
        elif _near(xi, hi):
            out.append(ActiveBound(var.label, "upper", float(hi)))
    return out


def _near_all(values: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """``_near`` of each of ``values`` to its bound (one pass over every constraint row)."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(bounds) & (np.abs(values - bounds) <= ACTIVE_TOL * np.maximum(1.0, np.abs(bounds)))


def _active_constraints(problem: Problem, g: np.ndarray, entry: _Entry) -> list[ActiveConstraint]:
    out, i = [], 0
    near_lower, near_upper = _near_all(g, entry.lbg), _near_all(g, entry.ubg)
    for c, n in zip(problem.nlp_constraints, entry.sizes):
        gc, lower, upper = g[i:i + n], near_lower[i:i + n], near_upper[i:i + n]
        i += n
        if c.kind == "state" or not (lower.any() or upper.any()):  # equalities: always "active"
            continue
        if c.kind == "epigraph":
            for j in np.flatnonzero(lower):  # this axle is (one of) the worst: t - W_i at its bound 0
                axle = problem.study.vehicle.axle_names[problem.study.objective.axles[j]]
                out.append(ActiveConstraint("max_axle_epigraph", axle=axle, value=float(gc[j])))
            continue
        for j in np.flatnonzero(lower | upper):
            element = int(j) if c.elements is None else int(c.elements[j])  # in the full constraint
            for side, bound, near in (("lower", c.lower, lower), ("upper", c.upper, upper)):
                if near[j]:
                    out.append(ActiveConstraint(c.label, element=element, side=side, bound=float(bound * c.scale),
                                                value=float(gc[j] * c.scale)))
    return out
