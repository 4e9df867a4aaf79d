"""The duty cycle as one casadi graph of the design: routes x load cases, then IPOPT.

For load case l and route r the per-axle totals (``models.route.route_function``)
are exact functions of the design d. The wear of load case l per metre of the
duty cycle is ``w_l = sum_r share_r W_rl / D_r`` (Eq. 11 index, S = 1 m per
metre driven); the objective is the study's measure (total or max over the
chosen axles) of

- ``expected``: sum_l share_l w_l (distance-weighted), or
- ``worst``: the worst load case, max_l measure(w_l) (robust),

with a max taken through an epigraph variable, so IPOPT sees smooth functions
with exact gradients and Hessians throughout. The study's handling
constraints (``optim.problem``) are kept as they are, and each locked axle's
inner road-wheel angle at the route stations that can come near its lock is a
constraint too (``optim.routes._lock``: the optimum is drivable at every station).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models.route import TOTALS, param_args, route_function
from models.vehicle import Vehicle, VehicleParams
from optim.core._design import design_function, initial_values
from optim.core._sobol import scale, sobol
from optim.objectives import MEASURES, axle_scale
from optim.routes import Route, distinct_rows
from optim.routes import _lock as lock
from optim.routes import _newton as newton
from optim.routes._lock import ROUNDS, constraint_rows, violations
from optim.routes._traction import splits
from optim.runtime._caches import Store
from optim.schema import SolverSpec

if TYPE_CHECKING:
    from collections.abc import Sequence

    from numpy.typing import ArrayLike

    from optim.problem import Problem
    from optim.routes._loadcases import LoadCase
    from optim.routes._lock import Stations
    from optim.routes._spec import LongitudinalSpec, RouteBlockSpec
    from optim.runtime._caches import Caches
    from optim.study import Objective, Study, Variable


@dataclass
class AxleData:
    """Per load case: longitudinal slip stiffness [N] and drive/brake splits per axle."""

    longitudinal_stiffness: np.ndarray
    drive_split: np.ndarray
    brake_split: np.ndarray
    rolling_resistance: float


def axle_data(lon: LongitudinalSpec, vehicle: Vehicle) -> AxleData:
    """From the ``route.longitudinal`` block (``optim.routes._spec.LongitudinalSpec``) and the load case's vehicle."""
    loads = np.array([a.load for a in vehicle.axles])
    drive, brake = splits(lon, vehicle)
    down = loads > 0
    # a lifted axle's slip stiffness is a placeholder: its force is 0, so is its slip work
    return AxleData(np.where(down, lon.slip_stiffness_per_load * loads, 1.0), drive, brake, lon.rolling_resistance)


def route_totals(vehicle: Vehicle, variables: tuple[Variable, ...], route: Route, data: AxleData, d: ca.MX | np.ndarray,
                 stations: Store | newton.StationFunctions | None = None) -> dict:
    """Per-axle totals (lateral_work, longitudinal_work, wear) [J] of one route at design d (MX or numbers).
    ``stations``: the store that keeps the Newton-solved station functions (``optim.routes._newton.route_function``;
    None: built for this call, for d numbers only: an MX graph calls them later)."""
    x, C, s, load = design_function(vehicle, variables)(d)
    base = vehicle.params()
    p = VehicleParams(x=x, cornering_stiffness=C, steer=s, load=load, mass=base.mass,
                      yaw_inertia=base.yaw_inertia, reference_load=base.reference_load)
    args = param_args(p, ca.DM(data.longitudinal_stiffness), ca.DM(data.drive_split), ca.DM(data.brake_split),
                      data.rolling_resistance)
    setup = vehicle.tyre_setup()
    columns = (route.curvature, route.speed, route.acceleration, np.asarray(route.crossfall), np.asarray(route.grade), route.ds)
    solved = (route.curvature != 0) | (route.crossfall != 0)
    if setup.closed_form or not solved.any():
        f = (route_function(vehicle.n_axles, route.n, setup) if setup.closed_form  # linear tyres
             else newton.route_function(setup, vehicle.n_axles, route.n, stations=stations))  # saturating: solved at speed
        return dict(zip(TOTALS + ("residual",), f(*args, *[ca.DM(v[None, :]) for v in columns])))
    # Newton-solved stations (saturating tyres, exact kinematics): only the curved or cross-sloped ones need
    # it, and each distinct one once (``optim.routes.distinct_rows``). On a flat straight every model has zero slip and
    # no traction to hold a turn, so the closed form is exact there
    rows, ds = distinct_rows([c[solved] for c in columns[:-1]], route.ds[solved])
    f = newton.route_function(setup, vehicle.n_axles, ds.size, stations=stations)  # solved at speed (optim.routes._newton)
    bent = dict(zip(TOTALS + ("residual",), f(*args, *[ca.DM(v[None, :]) for v in rows + [ds]])))
    if solved.all():
        return bent
    g = route_function(vehicle.n_axles, int((~solved).sum()))
    straight = dict(zip(TOTALS, g(*args, *[ca.DM(v[~solved][None, :]) for v in columns])))
    return {**{k: bent[k] + straight[k] for k in TOTALS}, "residual": bent["residual"]}


@dataclass
class DutyProblem:
    d: ca.MX
    terms: list  # smooth scalar MX; the objective is their max
    objective: ca.MX
    totals: dict  # (route name, case name) -> dict of per-axle MX totals
    route_shares: list = field(default_factory=list)  # (name, share, distance [m]) per route
    constraints: list = field(default_factory=list)  # (expr MX, lower, upper, label)
    # the design's bounds and start, one per variable (``build`` sets them)
    lower: np.ndarray = field(default_factory=lambda: np.zeros(0))
    upper: np.ndarray = field(default_factory=lambda: np.zeros(0))
    x0: np.ndarray = field(default_factory=lambda: np.zeros(0))
    variables: tuple[Variable, ...] = ()
    lock: list = field(default_factory=list)  # optim.routes._lock.Stations per route and load case with a lock
    # the station functions the graph calls (on optim.runtime._caches.Caches.stations): their station solves live as long as it
    stations: newton.StationFunctions = field(default_factory=newton.StationFunctions)

    def add_lock(self, st: Stations, idx: Sequence[int] | np.ndarray) -> None:
        """The lock at stations ``idx`` of ``st`` (``optim.routes._lock.Stations``) as constraints."""

        self.constraints += constraint_rows(st, self.variables, self.d, idx, self.stations)
        st.constrained = sorted(set(st.constrained) | set(idx))

    def lock_violations(self, x: ArrayLike) -> int:
        """Add every station beyond a lock at design x that is not yet a constraint; how many were added."""

        added = 0
        for st in self.lock:
            new = violations(st, self.variables, x)
            if new:
                self.add_lock(st, new)
                added += len(new)
        return added

    def lock_stations(self) -> int:
        return sum(len(st.constrained) for st in self.lock)

    def functions(self) -> tuple[ca.Function, ca.Function, list[tuple[str, str]]]:
        if not hasattr(self, "_functions"):
            keys = list(self.totals)
            outs = [ca.vertcat(*[self.totals[k][t] for t in ("lateral_work", "longitudinal_work", "wear")]) for k in keys]
            self._functions = (ca.Function("duty_objective", [self.d], [self.objective]),
                               ca.Function("duty_totals", [self.d], outs), keys)
        return self._functions

    def residual_function(self) -> ca.Function:
        """d -> the largest equilibrium residual (relative to M g) over every Newton-solved station of every
        route and load case (0 for the closed-form stations): a design whose stations lose their steady state
        (a saturating tyre's fold, a curve the exact kinematics cannot drive) has a large one."""
        if not hasattr(self, "_residual"):
            res = [t["residual"] for t in self.totals.values() if "residual" in t]
            self._residual = ca.Function("duty_residual", [self.d], [ca.mmax(ca.vertcat(*res)) if res else ca.MX(0)])
        return self._residual

    def objective_value(self, x: ArrayLike) -> float:
        return float(self.functions()[0](np.asarray(x, float)))

    def totals_at(self, x: ArrayLike, n_axles: int) -> dict:
        f, keys = self.functions()[1], self.functions()[2]
        res = f(np.asarray(x, float))
        res = res if isinstance(res, (list, tuple)) else [res]
        out = {}
        for k, r in zip(keys, res):
            v = np.array(r).ravel().reshape(3, n_axles)
            out[k] = {"lateral_work": v[0], "longitudinal_work": v[1], "wear": v[2]}
        return out

    @property
    def hessian(self) -> str:
        """IPOPT's hessian_approximation: exact, unless a route's stations are Newton-solved, whose graph is
        exact to the order ``optim.routes._newton.DERIVATIVES`` says (their totals carry a residual)."""
        newton_solved = any("residual" in t for t in self.totals.values())
        return newton.HESSIAN[newton.DERIVATIVES] if newton_solved else "exact"


def _quantity(t: dict, measure: str, objective: Objective, tread_mass: np.ndarray | None) -> ca.MX:
    """Per-axle totals the measure reduces: the Eq. 11 index, or friction work (lateral and longitudinal)
    times the measure's per-axle factor (``optim.objectives.axle_scale``); with ``tread_mass`` [kg per axle]
    friction work over it."""
    work = t["lateral_work"] + t["longitudinal_work"]
    if tread_mass is not None:
        return work / ca.DM(tread_mass)
    if MEASURES[measure].BASIS == "index":
        return t["wear"]
    return work * ca.DM(axle_scale(measure, objective))


def objective_terms(per_case: list, cases: Sequence[LoadCase], block: RouteBlockSpec, measure: str) -> list:
    """The terms whose largest is the duty-cycle objective, from each load case's per-axle quantity (casadi or
    numpy, one column): their expectation over the load cases or each case, summed or each axle."""
    groups: list = [sum(lc.share * w for lc, w in zip(cases, per_case))] if block.objective.aggregate == "expected" else per_case
    terms = []
    for w in groups:
        terms += [ca.sum1(w)] if MEASURES[measure].REDUCE == "sum" else [w[i] for i in range(w.shape[0])]
    return terms


def build(study: Study, routes: Sequence[Route], cases: Sequence[LoadCase], block: RouteBlockSpec, measure: str,
          axles: Sequence[int], tread_mass: np.ndarray | None = None, caches: Caches | None = None) -> DutyProblem:
    """The duty-cycle problem; with ``tread_mass`` [kg per axle] the quantity is each axle's friction work
    per metre over its usable tread mass [J/(m kg)] - proportional to the rate at which its tread wears out,
    so max_axle then maximises the km until the first tyres need replacing - instead of the Eq. 11 index.
    ``caches``: the run's owner (``optim.runtime._caches``), whose station functions the problem shares (None: its own)."""
    variables = study.variables
    stations = newton.StationFunctions(caches.stations) if caches is not None else newton.StationFunctions()
    d = ca.MX.sym("d", len(variables))
    totals, per_case = {}, []
    for lc in cases:
        data = axle_data(block.longitudinal, lc.vehicle)
        w: ca.MX = 0  # the sum over the routes below (MX)
        for r in routes:
            t = route_totals(lc.vehicle, variables, r, data, d, stations)
            totals[(r.name, lc.name)] = t
            w = w + r.share * _quantity(t, measure, study.objective, tread_mass) / r.distance
        per_case.append(w[list(axles)])
    terms = objective_terms(per_case, cases, block, measure)
    objective = terms[0]
    for term in terms[1:]:
        objective = ca.fmax(objective, term)

    prob = DutyProblem(d, terms, objective, totals, route_shares=[(r.name, r.share, r.distance) for r in routes],
                       lower=np.array([v.bounds[0] for v in variables], float),
                       upper=np.array([v.bounds[1] for v in variables], float),
                       x0=initial_values(study.vehicle, variables), variables=tuple(variables), stations=stations)
    if variables:
        _lock_constraints(prob, routes, cases, block)
    return prob


def _lock_constraints(prob: DutyProblem, routes: Sequence[Route], cases: Sequence[LoadCase], block: RouteBlockSpec) -> None:
    """The steering lock at the stations that can come near it (``optim.routes._lock``), as constraints."""

    designs = lock.screening_designs(prob.lower, prob.upper, prob.x0)
    for r in routes:
        for lc in cases:
            st = lock.stations(r, lc, block.longitudinal)
            if st is None:
                continue
            lock.screen(st, prob.variables, designs)
            idx, st.constrained = st.constrained, []
            prob.add_lock(st, idx)
            prob.lock.append(st)


def add_study_constraints(prob: DutyProblem, core_problem: Problem) -> None:
    """The core problem's handling/stability constraints (SX in its d) on the duty problem's d."""
    for c in core_problem.constraints:
        if c.kind == "epigraph":
            continue
        f = ca.Function("g", [core_problem.d], [c.expr])
        prob.constraints.append((f(prob.d), c.lower, c.upper, c.label))


def multistart(prob: DutyProblem, starts: int, seed: int = 0, options: SolverSpec | None = None) -> dict:
    """IPOPT from the start and from ``starts`` scrambled-Sobol points in the bounds (scipy.stats.qmc); the best."""
    unit = sobol(len(prob.x0), 2 ** max(0, int(np.ceil(np.log2(starts)))), seed)  # qmc.Sobol(..., seed=seed).random_base2's
    points = scale(unit[:starts], prob.lower, prob.upper)
    runs = [solve(prob, options)] + [solve(prob, options, x0) for x0 in points]
    ok = [r for r in runs if r["success"]] or runs
    best = min(ok, key=lambda r: r["objective"])
    spread = max(r["objective"] for r in ok) / best["objective"] - 1 if best["objective"] > 0 else 0.0
    return dict(best, starts=len(runs), converged=sum(r["success"] for r in runs), objective_spread=spread,
                optima=[r["x"] for r in ok])


def solve(prob: DutyProblem, options: SolverSpec | None = None, x0: ArrayLike | None = None) -> dict:
    """IPOPT with exact derivatives; the max over terms through an epigraph variable. A station found beyond a
    lock at the optimum joins the constraints and IPOPT solves again from there (``optim.routes._lock``)."""

    res = _solve(prob, options, x0)
    rounds = iterations = 0
    while rounds < ROUNDS and prob.lock_violations(res["x"]):
        rounds += 1
        iterations += res["iterations"]
        res = dict(_solve(prob, options, res["x"]), objective_start=res["objective_start"])
    out = dict(res, iterations=res["iterations"] + iterations)
    if prob.lock:
        out.update(lock_stations=prob.lock_stations(), lock_rounds=rounds)
    return out


def _solve(prob: DutyProblem, options: SolverSpec | None = None, x0: ArrayLike | None = None) -> dict:
    options = options or SolverSpec()  # the study's solver block
    nt = 1 if len(prob.terms) > 1 else 0
    f0 = prob.objective_value(prob.x0)
    scale = 1.0 / f0 if np.isfinite(f0) and f0 > 0 else 1.0
    t = ca.MX.sym("t", nt)
    x = ca.vertcat(prob.d, t)
    g, lbg, ubg = [], [], []
    for expr, lo, hi, _ in prob.constraints:
        g.append(expr)
        lbg += [lo] * expr.numel()
        ubg += [hi] * expr.numel()
    if nt:
        for term in prob.terms:
            g.append(t * (1 / scale) - term)
            lbg.append(0.0)
            ubg.append(np.inf)
        f = t
    else:
        f = prob.terms[0] * scale
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.tol": options.tol, "ipopt.max_iter": options.max_iter,
            "ipopt.max_wall_time": options.timeout_s,  # the solver block's limit on each solve
            "ipopt.hessian_approximation": prob.hessian}
    solver = ca.nlpsol("duty_cycle", "ipopt", {"x": x, "f": f, "g": ca.vertcat(*g) if g else ca.MX(0, 1)}, opts)
    start = prob.x0 if x0 is None else np.asarray(x0, float)
    x0 = np.concatenate([start, [prob.objective_value(start) * scale] * nt])
    sol = solver(x0=x0, lbx=np.concatenate([prob.lower, [-np.inf] * nt]), ubx=np.concatenate([prob.upper, [np.inf] * nt]),
                 lbg=lbg, ubg=ubg)
    stats = solver.stats()
    xd = np.array(sol["x"]).ravel()[: len(prob.x0)]
    return {"x": xd.tolist(), "objective": prob.objective_value(xd), "objective_start": float(prob.objective_value(start)),
            "status": stats.get("return_status", "unknown"), "success": bool(stats.get("success", False)),
            "iterations": int(stats.get("iter_count", 0)), "hessian": prob.hessian}
