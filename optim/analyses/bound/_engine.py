"""Convex lower bound on the wear of any steering relation (cvxpy).

On a fixed path (yaw rate omega = V/R at every speed V) let every steerable
axle j steer on its own, ``delta_j``, free at each speed. The slip angles are
affine in ``z = (beta, delta_1..delta_m)``::

    alpha_i = beta + x_i omega / V - delta_i           (seed Eq. 15)

and the steady state is two linear equations in z (``A (beta, omega) + B delta = 0``
of the model's state and input matrices: lateral force and yaw moment
balance). The wear of axle i at speed k is ``c_i alpha_ik^2`` with
``c_i = Ab C_i S F_N,i / F_N0`` (Eq. 11), so

- ``total``: minimise sum_k w_k sum_i c_i alpha_ik^2 -> a convex QP, separable by speed;
- ``max_axle``: minimise t subject to sum_k w_k c_i alpha_ik^2 <= t for each
  chosen axle i -> a second-order cone program coupling all speeds.

A fixed linkage (delta_j = s_j delta for constant gains s_j) is one feasible
point of the same program, so the optimum is a lower bound on the objective of
every fixed steering relation of this vehicle (geometry, tyres and loads as
given), with or without handling constraints.

The coefficients (the affine map to alpha, the equilibrium rows, the wear
coefficients) are taken from the model's own casadi expressions
(``models.single_track.slip_angles``, ``state_matrix``, ``input_matrix``,
``models.wear.wear_index``) by evaluating them and their Jacobians; no physics
is retyped here. All values SI (rad, N m).
"""
from __future__ import annotations

import time
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from types import ModuleType, SimpleNamespace
from typing import TYPE_CHECKING, Any, cast

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from models.single_track import input_matrix, slip_angles, state_matrix
from models.wear import wear_index
from optim.objectives import MEASURES, axle_scale
from optim.problem import Graph
from optim.results import Section

if TYPE_CHECKING:
    import cvxpy as cp

    from models.vehicle import Vehicle, VehicleParams
    from optim.routes import Route
    from optim.runtime._caches import Caches
    from optim.study import Maneuver, Objective, Study, Variable


SOLVER = "CLARABEL"
CLOSED_FORM = "closed form"  # the route bound's solver where each station has one feasible steering or no lateral demand
SOLVER_OPTIONS = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10}  # on the scaled program
ROUTE_SOLVER_OPTIONS = {"tol_gap_abs": 1e-7, "tol_gap_rel": 1e-7, "tol_feas": 1e-7}  # ~1e4 stations: tighter stalls (AlmostSolved)
TIE_WEIGHT = 1e-9  # max_axle tie-break: weight of the total wear beside the multiplier-weighted sum
TIE_TOLERANCE = 1e-8  # max_axle tie-break: accepted when its worst axle is within this of the bound


class TimeLimit(Exception):
    """The convex solver reached its time limit before it converged: its iterate bounds nothing."""

    def __init__(self, time_limit: float) -> None:
        self.time_limit = time_limit
        super().__init__(f"the convex solver ({SOLVER}) reached its time limit of {time_limit:g} s before converging")


def _solve(prob: cp.Problem, options: dict, time_limit: float | None) -> None:
    """``prob.solve`` with ``SOLVER``; ``time_limit`` [s] is the solver's own (its iterations, not cvxpy's compiling).
    Raises ``TimeLimit`` when the solver stopped at it."""
    with warnings.catch_warnings(record=True) as caught:  # cvxpy's "may be inaccurate": said by TimeLimit instead
        warnings.simplefilter("always")
        prob.solve(solver=SOLVER, **options, **({"time_limit": time_limit} if time_limit is not None else {}))
    stats = prob.solver_stats
    if time_limit is not None and prob.status == "user_limit" and (stats is None or (stats.solve_time or 0.0) >= time_limit):
        raise TimeLimit(time_limit)
    for w in caught:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)


@dataclass
class SpeedCoefficients:
    """At one speed: alpha = G z + a0 [rad]; equilibrium E z + e0 = 0 (rows of unit norm)."""

    G: np.ndarray  # n_axles x (1 + m)
    a0: np.ndarray  # n_axles
    E: np.ndarray  # 2 x (1 + m)
    e0: np.ndarray  # 2


@dataclass(frozen=True)
class BoundResult(Section):
    """Solution of the bound program; per-speed lists, per-axle as n_speeds x n_axles (SI)."""

    measure: str
    status: str
    fun: float  # the bound [N m]
    steerable: list  # axle names, the first is the reference of the steer ratios
    beta: list = field(default_factory=list)  # rad
    delta: list = field(default_factory=list)  # n_speeds x n_axles, rad (0 for unsteered axles)
    slip_angles: list = field(default_factory=list)  # n_speeds x n_axles, rad
    wear: list = field(default_factory=list)  # n_speeds x n_axles, N m
    axle_wear: list = field(default_factory=list)  # speed-weighted sums per axle, N m
    steer_ratio: dict = field(default_factory=dict)  # axle name -> per-speed delta_j / delta_ref (nan: not fixed by wear)
    steer_determined: list = field(default_factory=list)  # per speed: does the wear fix the steering?
    equilibrium_residual: float = float("nan")  # max |E z + e0| (unit-norm rows, rad)
    solver: str = SOLVER


def wear_coefficients(p: VehicleParams, abrasion: float = 1.0, distance: float = 1.0) -> np.ndarray:
    """c_i [N m/rad^2]: the wear index of Eq. 11 at alpha = 1 rad."""
    return np.array(ca.evalf(wear_index(p.cornering_stiffness, 1.0, p.load, p.reference_load, abrasion, distance))).ravel()


def measure_coefficients(p: VehicleParams, maneuver: Maneuver, objective: Objective, measure: str) -> np.ndarray:
    """c_i [per rad^2] of ``measure``'s per-axle sums at alpha = 1 rad (linear tyres): the Eq. 11 index's
    ``wear_coefficients``, or C_i times the measure's per-axle factor (1, 1/tyres, 1/(tyres x tread mass))."""

    if MEASURES[measure].BASIS == "index":
        return wear_coefficients(p, maneuver.abrasion, maneuver.distance)
    return np.array(ca.evalf(p.cornering_stiffness)).ravel() * axle_scale(measure, objective)


def _summed(measure: str) -> bool:

    return MEASURES[measure].REDUCE == "sum"


def speed_coefficients(p: VehicleParams, steerable: Sequence[int], speed: float, radius: float) -> SpeedCoefficients:
    """The affine slip angles and equilibrium rows in z = (beta, delta_steerable) at one speed.

    ``p``: numeric VehicleParams; ``steerable``: axle indices; ``speed`` [m/s],
    ``radius`` [m] of the path (omega = V/R).
    """
    n = p.x.shape[0]
    z = ca.SX.sym("z", 1 + len(steerable))
    delta = ca.SX.zeros(n)
    for j, i in enumerate(steerable):
        delta[i] = z[1 + j]
    yaw_rate = speed / radius
    # slip_angles subtracts steer * input: with gains = delta and input 1 it is alpha_i = beta + x_i w/V - delta_i
    alpha = slip_angles(replace(p, steer=delta), speed, 1.0, z[0], yaw_rate)
    eq = ca.mtimes(state_matrix(p, speed), ca.vertcat(z[0], yaw_rate)) + ca.mtimes(input_matrix(p, speed), delta)
    f = ca.Function("coeff", [z], [alpha, ca.jacobian(alpha, z), eq, ca.jacobian(eq, z)])
    a0, G, e0, E = (np.array(v) for v in f(np.zeros(z.shape[0])))
    norm = np.linalg.norm(E, axis=1)
    return SpeedCoefficients(G=G, a0=a0.ravel(), E=E / norm[:, None], e0=e0.ravel() / norm)


def steerable_axles(vehicle: Vehicle, variables: Sequence[Variable] = (), names: Sequence[str] | None = None) -> list[int]:
    """Axles that may steer in the bound: ``names`` if given, else steer gain != 0 or a steer variable."""
    if names:
        return [vehicle.index(a) for a in names]
    design = {v.axle for v in variables if v.kind == "steer"}
    return [i for i, a in enumerate(vehicle.axles) if a.steer != 0 or a.name in design]


def study_graph(vehicle: Vehicle, maneuver: Maneuver, objective: Objective, measure: str, caches: Caches | None = None) -> Graph:
    """The problem graph (``optim.problem.Graph``) of a study on this vehicle, path and objective (shared
    through ``caches``, ``optim.runtime._caches``; None: built here)."""

    # the parts of a study that a graph reads
    study = cast("Study", SimpleNamespace(vehicle=vehicle, maneuver=maneuver, objective=objective, constraints=()))
    return Graph.build(study, "fixed_path", measure, caches=caches)


def reference_value(graph: Graph, p: VehicleParams, maneuver: Maneuver) -> float:
    """The objective of the vehicle's own steering relation (a feasible point, used to scale)."""
    return float(graph(p, maneuver.radius, maneuver.abrasion, maneuver.distance)["objective"])


def solve_bound(vehicle: Vehicle, maneuver: Maneuver, objective: Objective, measure: str | None = None,
                steerable: Sequence[int] | None = None, graph: Graph | None = None, time_limit: float | None = None,
                caches: Caches | None = None) -> BoundResult:
    """The convex lower bound of ``measure`` (default: the objective's) for ``vehicle`` on the fixed path.

    ``maneuver``: resolved Maneuver (speeds [m/s], radius [m], abrasion, distance);
    ``objective``: resolved Objective (axle indices, speed weights);
    ``steerable``: axle indices (default ``steerable_axles(vehicle)``);
    ``graph``: the study's problem graph under ``fixed_path`` and ``measure`` (built when not given);
    ``time_limit`` [s]: the solver's (``TimeLimit`` when reached; the max_axle tie-break gets what is left,
    and past it the cone program's own optimum stands).
    """
    import cvxpy as cp  # start-up time: cvxpy loads only when used (python -X importtime)

    measure = measure or objective.measure
    steerable = list(steerable if steerable is not None else steerable_axles(vehicle))
    p = vehicle.params()
    c = measure_coefficients(p, maneuver, objective, measure)
    w = np.asarray(objective.speed_weights, float)
    chosen = list(objective.axles)
    radius = cast(float, maneuver.radius)  # a fixed path's (the bound's validation)
    coeffs = [speed_coefficients(p, steerable, v, radius) for v in maneuver.speeds]
    if graph is None or graph.measure != measure or graph.kind != "fixed_path":
        graph = study_graph(vehicle, maneuver, objective, measure, caches)
    scale = reference_value(graph, p, maneuver)
    scale = scale if np.isfinite(scale) and scale > 0 else 1.0

    K, m = len(coeffs), 1 + len(steerable)
    Z = cp.Variable((K, m))
    # sqrt of each speed-weighted wear term, scaled: r_ik = sqrt(w_k c_i / scale) alpha_ik
    r = [cp.multiply(np.sqrt(w[k] * c[chosen] / scale), co.G[chosen] @ Z[k] + co.a0[chosen]) for k, co in enumerate(coeffs)]
    cons = [co.E @ Z[k] + co.e0 == 0 for k, co in enumerate(coeffs)]
    axle_sums = cp.sum(cp.vstack([cp.square(rk) for rk in r]), axis=0)  # per chosen axle
    start = time.monotonic()
    if _summed(measure):
        prob = cp.Problem(cp.Minimize(cp.sum(axle_sums)), cons)
        _solve(prob, SOLVER_OPTIONS, time_limit)
    else:
        t = cp.Variable()
        epigraph = axle_sums <= t
        prob = cp.Problem(cp.Minimize(t), cons + [epigraph])
        _solve(prob, SOLVER_OPTIONS, time_limit)
        if Z.value is not None:
            stage1 = _result(vehicle, measure, str(prob.status), Z.value, coeffs, steerable, c, w, chosen)
            left = None if time_limit is None else max(0.0, time_limit - (time.monotonic() - start))
            tie = _tie_break(cp, Z, cons, axle_sums, epigraph.dual_value, left)
            if tie is None:
                return stage1
            out = _result(vehicle, measure, stage1.status, tie, coeffs, steerable, c, w, chosen)
            if not out.fun <= stage1.fun * (1 + TIE_TOLERANCE):
                return stage1
            return replace(out, fun=min(out.fun, stage1.fun))
    names = [vehicle.axle_names[i] for i in steerable]
    if Z.value is None:
        return BoundResult(measure, str(prob.status), float("nan"), names)
    return _result(vehicle, measure, str(prob.status), Z.value, coeffs, steerable, c, w, chosen)


def steering_determined(co: SpeedCoefficients, chosen: Sequence[int], rtol: float = 1e-9) -> bool:
    """Does the chosen axles' wear fix the steering at this speed?

    No when a steering change that keeps the equilibrium (null space of E)
    leaves every chosen slip angle unchanged: e.g. on two axles the two balance
    equations alone fix both slip angles, whatever the axles steer.
    """
    from scipy.linalg import null_space  # start-up time: scipy.linalg loads only when used (python -X importtime)

    N = null_space(co.E)
    if N.shape[1] == 0:
        return True
    sv = np.linalg.svd(co.G[list(chosen)] @ N, compute_uv=False)
    return sv.size == N.shape[1] and sv.min() > rtol * max(1.0, float(np.linalg.norm(co.G)))


def _tie_break(cp: ModuleType, Z: cp.Variable, cons: list[cp.Constraint], axle_sums: cp.Expression,
               multipliers: np.ndarray | None, time_limit: float | None = None) -> np.ndarray | None:
    """The max_axle optimum as the minimiser of its Lagrangian: sum_i lambda_i S_i (+ a trace of sum_i S_i).

    The epigraph program's minimisers all minimise the multiplier-weighted sum of
    the axles' wear sums under the equilibrium rows; that equality-constrained QP
    is solved far more accurately than the cone program resolves the steering at
    speeds whose wear hardly counts in the worst axle's sum. The trace of the
    total wear picks one minimiser where the weighted sum leaves several.
    Returns Z or None.
    """
    if multipliers is None:
        return None
    lam = np.clip(np.asarray(multipliers, float).ravel(), 0.0, None)
    if not lam.sum() > 0:
        return None
    lam = lam / lam.sum()
    prob = cp.Problem(cp.Minimize(lam @ axle_sums + TIE_WEIGHT * cp.sum(axle_sums)), cons)
    try:
        _solve(prob, SOLVER_OPTIONS, time_limit)
    except (cp.error.SolverError, TimeLimit):
        return None
    return Z.value if prob.status == "optimal" and Z.value is not None else None


def _result(vehicle: Vehicle, measure: str, status: str, Zv: np.ndarray, coeffs: list[SpeedCoefficients], steerable: list[int],
            c: np.ndarray, w: np.ndarray, chosen: list[int]) -> BoundResult:
    """Evaluate the solution exactly (not the solver's objective)."""
    n = vehicle.n_axles
    alpha = np.array([co.G @ Zv[k] + co.a0 for k, co in enumerate(coeffs)])  # K x n
    wear = alpha**2 * c[None, :]
    axle_wear = wear.T @ w
    fun = float(axle_wear[chosen].sum() if _summed(measure) else axle_wear[chosen].max())
    delta = np.zeros((len(coeffs), n))
    delta[:, steerable] = Zv[:, 1:]
    ratios = {}
    ref = steerable[0]
    determined = [bool(w[k] > 0 and steering_determined(co, chosen)) for k, co in enumerate(coeffs)]
    for i in steerable[1:]:
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(determined, delta[:, i] / delta[:, ref], np.nan)
        ratios[vehicle.axle_names[i]] = ratio.tolist()
    resid = max(float(np.abs(co.E @ Zv[k] + co.e0).max()) for k, co in enumerate(coeffs))
    return BoundResult(
        measure=measure,
        status=status,
        fun=fun,
        steerable=[vehicle.axle_names[i] for i in steerable],
        beta=Zv[:, 0].tolist(),
        delta=delta.tolist(),
        slip_angles=alpha.tolist(),
        wear=wear.tolist(),
        axle_wear=axle_wear.tolist(),
        steer_ratio=ratios,
        steer_determined=determined,
        equilibrium_residual=resid,
    )


# ---------------------------------------------------------------- routes and duty cycles
@dataclass
class RouteBoundResult:
    """The convex bound over a duty cycle: steering free at every station of every route and load case (SI)."""

    measure: str
    aggregate: str
    status: str
    fun: float  # the bound per metre of the duty cycle in the measure's unit (Eq. 11: J/m with S = 1 m)
    steerable: list
    axle_wear: dict = field(default_factory=dict)  # load case -> per-axle measure's sums per metre at the bound's steering
    equilibrium_residual: float = float("nan")  # max over stations of |force and moment balance| / (M g)
    stations: int = 0
    solver: str = SOLVER

    def to_dict(self) -> dict:

        return asdict(self)


def route_bound(cases: Sequence[tuple[str, float, VehicleParams]], routes: Sequence[Route], steerable: Sequence[int], measure: str,
                aggregate: str, chosen: Sequence[int], names: Sequence[str] | None = None, scale: float = 1.0,
                objective: Objective | None = None, offsets: dict[str, ArrayLike] | None = None,
                time_limit: float | None = None) -> RouteBoundResult:
    """Least wear per metre of the duty cycle under ``measure`` if the ``steerable`` axles steered freely at every station.

    ``cases``: [(name, share, numeric VehicleParams)], each load case's vehicle at the design bounded;
    ``routes``: objects with ``curvature``, ``speed``, ``ds``, ``share``, ``distance`` (``optim.routes.Route``).
    At station k of route r in case l the slip angles ``alpha = beta + x kappa - delta`` (curvature form of
    seed Eq. 15, ``models.route``) are affine in z = (beta, delta_steerable) and the equilibrium is two
    linear equations, the lateral force ``sum_i C_i alpha_i = -M V^2 kappa`` and the yaw moment
    ``sum_i x_i C_i alpha_i = 0``, finite at V = 0. Each axle's wear per metre of case l is
    ``S_li = sum_r share_r / D_r sum_k ds_k c_li alpha_rki^2`` (c = C F_N / F_N0), a sum of per-station
    quadratic forms; ``measure`` (total or max_axle over ``chosen``) of ``sum_l share_l S_l`` (expected) or
    the largest over the cases (worst) is minimised: a QP (expected, total) or an SOCP. A fixed linkage
    is one feasible point of each station's program, so the optimum bounds from below every fixed
    steering relation of these vehicles on these routes. ``scale``: a wear of the size of the answer (the
    fixed linkage's), so the solver sees an objective near 1. ``time_limit`` [s]: the solver's (``TimeLimit``
    when reached).

    Under a physical measure (``optim.objectives``, ``BASIS = "friction_work"``) c_i = C_i times the
    measure's per-axle factor (1, 1/tyres, 1/(tyres x tread mass of one tyre) from ``objective``), and
    ``offsets`` (load case -> per-axle friction work per metre that the steering does not change: the
    longitudinal work of traction, braking, rolling resistance and grade [J/m]) is added to each axle's
    sum under the same factor. A constant per axle keeps each sum convex and the largest of them
    convex, so the program stays a QP (sums) or an SOCP (maxima). ``tread_life``'s value, the
    largest friction work per kg of tread, is bounded so; the life it sets, 1/(k x value), is not
    convex in the steering, but it is longest where the value is least, so 1/(k x bound) bounds the
    life from above.
    """
    import cvxpy as cp  # start-up time: cvxpy loads only when used (python -X importtime)


    n = cases[0][2].x.shape[0]
    m = 1 + len(steerable)
    G = np.zeros((n, m))
    G[:, 0] = 1.0
    for j, i in enumerate(steerable):
        G[i, 1 + j] = -1.0
    total_share = sum(r.share for r in routes)
    per_case, checks, parts, fixed = [], [], [], []
    for name, share, p in cases:
        x, C, load = (np.array(ca.evalf(getattr(p, k))).ravel() for k in ("x", "cornering_stiffness", "load"))
        M = float(ca.evalf(p.mass))
        physical = MEASURES[measure].BASIS != "index"
        factor = axle_scale(measure, cast("Objective", objective)) if physical else None  # a physical measure's study gives it
        c = C * factor if physical else wear_coefficients(p)
        S: Any = 0  # a cvxpy expression once the first route is added
        for r in routes:
            kappa, w = r.curvature, r.share / total_share * r.ds / r.distance
            crossfall = cast(np.ndarray, r.crossfall)  # zeros when the route gives none (Route.__post_init__)
            # the lateral acceleration the tyres carry: V^2 kappa cos phi + g sin phi (crossfall c = tan phi)
            demand = (r.speed**2 * kappa + 9.81 * crossfall) / np.sqrt(1.0 + crossfall**2)
            Z = cp.Variable((len(kappa), m))  # mrad: slip angles of a few mrad, so the solver sees numbers near 1
            alpha = 1e-3 * (Z @ G.T) + np.outer(kappa, x)
            root = np.sqrt(w)[:, None]  # one second-order cone per axle and route, not one per station
            S = S + cp.hstack([c[i] * cp.sum_squares(cp.multiply(root[:, 0], alpha[:, i])) for i in range(n)])
            parts.append((alpha, demand, C, M))
            fixed.append((Z, _fixed_steering(G, x, C, M, kappa, demand)))
            weight_n = M * 9.81  # the balances relative to the weight: rows near 1
            checks += [(alpha @ C + M * demand) / weight_n == 0, (alpha @ (x * C)) / (weight_n * max(abs(x))) == 0]
        if physical and offsets is not None:
            S = S + np.asarray(offsets[name], float) * factor
        per_case.append((name, share, S))
    chosen = list(chosen)

    summed = MEASURES[measure].REDUCE == "sum"

    def measured(S: cp.Expression) -> cp.Expression:
        return cp.sum(S[chosen]) if summed else cp.max(S[chosen])

    if aggregate == "expected":
        goal = measured(cast("cp.Expression", sum(share * S for _, share, S in per_case)))

    else:
        goal = cp.maximum(*[measured(S) for _, _, S in per_case]) if len(per_case) > 1 else measured(per_case[0][2])
    prob = cp.Problem(cp.Minimize(goal / (scale if np.isfinite(scale) and scale > 0 else 1.0)), checks)
    stations = sum(len(r.curvature) for r in routes)
    names = list(names) if names is not None else [str(i) for i in steerable]
    solver, status = SOLVER, "optimal"
    if all(z is not None for _, z in fixed):
        # each station's steering is the one its balances allow, or no station asks for a lateral force: the program's
        # optimum is known without a solver, whose interior point stalls at "inaccurate" on a single feasible point
        for Z, z in fixed:
            Z.value = z
        solver = CLOSED_FORM
    else:
        _solve(prob, ROUTE_SOLVER_OPTIONS, time_limit)
        status = str(prob.status)
        if prob.value is None or per_case[0][2].value is None:
            return RouteBoundResult(measure, aggregate, status, float("nan"), names, stations=stations)
    # evaluated exactly at the solution (not the solver's objective)
    wear = {name: np.asarray(S.value, float) for name, _, S in per_case}
    values = [float(np.sum(v[chosen]) if summed else np.max(v[chosen])) for v in wear.values()]
    if aggregate == "expected":
        mixed = cast(np.ndarray, sum(share * wear[name] for name, share, _ in per_case))

        fun = float(np.sum(mixed[chosen]) if summed else np.max(mixed[chosen]))
    else:
        fun = max(values)
    resid = max(float(np.max(np.abs(np.asarray(a.value) @ C + M * q))) / (M * 9.81) for a, q, C, M in parts)
    return RouteBoundResult(measure, aggregate, status, fun, names,
                            axle_wear={k: v.tolist() for k, v in wear.items()}, equilibrium_residual=resid,
                            stations=stations, solver=solver)


def _fixed_steering(G: np.ndarray, x: np.ndarray, C: np.ndarray, M: float, kappa: np.ndarray,
                    demand: np.ndarray) -> np.ndarray | None:
    """The route's Z [mrad] where the bound program needs no solver (None elsewhere): no station asks for a
    lateral force or a yaw moment (curvature and crossfall 0: zero slip, the least of every axle's sum), or
    one axle steers, so the force and moment balances fix (beta, delta) at every station (the only feasible point)."""
    if not (np.any(kappa) or np.any(demand)):
        return np.zeros((len(kappa), G.shape[1]))
    if G.shape[1] != 2:
        return None
    # balances of alpha = 1e-3 Z G^T + kappa x^T: Z B = R, row by row
    B = 1e-3 * np.column_stack([G.T @ C, G.T @ (x * C)])
    if np.linalg.cond(B) > 1e8:
        return None
    R = np.column_stack([-M * demand - kappa * (x @ C), -kappa * (x @ (x * C))])
    return np.linalg.solve(B.T, R.T).T
