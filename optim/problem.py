"""The study's problem graph: built once, consumed by the optimiser, sweep, search, sensitivity, Pareto and bound.

Two layers, each one casadi SX graph with exact derivatives:

- ``Graph``: the physics, objective and constraint metrics of the study as one
  ``casadi.Function`` of the *vehicle* (the columns and scalars of
  ``models.vehicle.VehicleParams``) and the maneuver's parameters
  (``value`` per speed, ``abrasion``, ``distance``). It knows the study's
  speeds, speed weights, chosen axles, measure and constraint metrics, but not
  the design variables, so every consumer feeds it its own vehicle: the
  optimiser and the search the designed vehicle, the sweep the designed
  vehicle at each path radius, the sensitivity analysis a vehicle of
  perturbed parameters, the bound the vehicle it bounds.
- ``Problem``: the graph at the designed vehicle ``optim.core._design.design_params(d)``
  (the design vector ``d`` moves axles, steer and tyres) with the maneuver's
  own parameter, plus the NLP's constraints (the study's handling limits,
  stability margin, steer authority, axle loads) and their bounds.

Feasibility has one definition, ``Problem.feasible(g, margin)``: the steady
state exists at every speed (stability margin > 0) and every constraint value
is within its bounds up to ``FEASIBILITY_TOL``, relative to the bound's size
(IPOPT holds them to 1e-9, ``constr_viol_tol``; a design the solver leaves on a
bound is feasible). ``Problem.violations(g)`` gives each constraint's relative
violation in optuna's convention (<= 0 within the bound).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, TypeVar

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from models import nonlinear
from models import roll as roll_model
from models.single_track import stiffness_moments
from models.steady_state import OUTPUTS, evaluate, linear_setup, state_evaluate, two_track_args
from models.turning import geometry_of
from models.vehicle import VehicleParams
from optim.core._design import baseline_values, design_params, initial_values
from optim.core._steering_lock import lock_key, lock_rows
from optim.metrics import METRICS, needs_geometry
from optim.objectives import MEASURES, axle_values, axle_weights, weighted_values
from optim.runtime._caches import Caches
from optim.runtime._fingerprint import digest, fingerprint_data
from optim.variables import KINDS
from optim.variables._groups import rear_group

if TYPE_CHECKING:  # not at run time: the study imports the stages, which import this module
    from models.axles import TyreSetup
    from models.roll import RollSetup
    from models.vehicle import Vehicle
    from optim.study import Maneuver, Objective, Study, Variable

T = TypeVar("T")


STABILITY_FLOOR = 1e-3  # keep stability margin and steer authority above this share of the baseline's
LOAD_FLOOR = 0.05  # keep every axle load above this share of its study value
FRICTION_MARGIN = 0.02  # keep friction use, fold and wheel lift this far away (see friction_constraints)
FEASIBILITY_TOL = 1e-7  # relative violation still feasible: 100 x IPOPT's constr_viol_tol

VEHICLE_INPUTS = ("x", "cornering_stiffness", "steer", "load", "mass", "yaw_inertia", "reference_load")
MANEUVER_INPUTS = ("value", "abrasion", "distance")
PER_SPEED = ("yaw_rate_gain",)
SCALARS = ("objective", "understeer_gradient", "equivalent_wheelbase", "authority")


@dataclass
class NlpConstraint:
    label: str
    expr: ca.SX
    lower: float
    upper: float
    kind: str = "handling"  # handling | stability | epigraph | load | friction | lock
    scale: float = 1.0  # expr, lower and upper are divided by it (IPOPT sees numbers near 1)
    elements: tuple | None = None  # the full constraint's elements this one keeps (None: all; see implied_rows)


def axle_wear_sums(wear: ca.SX, objective: Objective) -> ca.SX:
    """Chosen axles' speed-weighted wear sums; ``wear`` is n_axles x n_speeds."""
    w = ca.DM(list(objective.speed_weights))
    return ca.mtimes(wear, w)[list(objective.axles)]


def measured_sums(measure: str, out: dict, objective: Objective, weights: ca.SX | None = None) -> ca.SX:
    """The chosen axles' speed-weighted sums that ``measure`` reduces, from outputs with ``wear`` (the
    Eq. 11 index) and ``friction_work`` (-F alpha per axle [J/m]), each n_axles x n_speeds. ``weights``:
    symbols standing for the measure's ``axle_weights`` (the parametric NLP, ``parametric_nlp``)."""
    if weights is not None:
        return weighted_values(weights, out["wear"], out["friction_work"], objective)
    return axle_values(measure, out["wear"], out["friction_work"], objective)


def metric_expr(p: VehicleParams, metric: str, speed: float | None = None, vehicle: Vehicle | None = None) -> ca.SX:
    """A constraint metric of vehicle ``p`` (the ``optim.metrics`` registry); a geometry metric takes the
    low-speed geometry of ``vehicle`` (the study's: what the design does not move); a roll metric the
    study's vehicle, which has the static roll model."""
    if needs_geometry(metric):

        if vehicle is None:
            raise ValueError(f"metric '{metric}' needs the study's vehicle (its low-speed geometry)")
        return METRICS[metric].value(p, speed, geometry_of(vehicle))
    if getattr(METRICS[metric], "NEEDS_ROLL", False):
        return METRICS[metric].value(p, speed, vehicle)
    return METRICS[metric].value(p, speed)


def violations(g: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> np.ndarray:
    """Relative violation of each constraint value (rows of ``g``; columns: designs), <= 0 within its bounds.

    v_j = max(lower_j - g_j, g_j - upper_j) / max(|lower_j|, |upper_j|) over the finite bounds (1 if none).
    """
    g, lower, upper = np.asarray(g, float), np.asarray(lower, float), np.asarray(upper, float)
    shape = (-1,) + (1,) * (g.ndim - 1)
    size = np.maximum(np.where(np.isfinite(lower), np.abs(lower), 0.0), np.where(np.isfinite(upper), np.abs(upper), 0.0))
    size = np.where(size > 0, size, 1.0).reshape(shape)
    with np.errstate(invalid="ignore"):
        return np.fmax(lower.reshape(shape) - g, g - upper.reshape(shape)) / size


def feasible(g: ArrayLike, margin: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> np.ndarray | bool:
    """The one feasibility test: a steady state at every speed and every violation <= FEASIBILITY_TOL.

    ``g`` (n_g, or n_g x N designs) and ``margin`` (n_speeds, or n_speeds x N) as
    ``Problem.check_function`` gives them; ``lower``, ``upper``: ``Problem.g_bounds``.
    """
    g, margin = np.asarray(g, float), np.asarray(margin, float)
    ok = np.all(margin > 0, axis=0)
    if g.shape[0]:
        ok = ok & np.all(np.isfinite(g), axis=0) & np.all(violations(g, lower, upper) <= FEASIBILITY_TOL, axis=0)
    return ok


def graph_key(study: Study, kind: str, measure: str | None, setup: TyreSetup | None = None) -> tuple:
    """What a ``Graph`` depends on: everything of the study but its vehicle's and maneuver's numbers."""

    geometry = geometry_of(study.vehicle) if any(needs_geometry(c.metric) for c in study.constraints) else None
    return (study.vehicle.n_axles, tuple(study.maneuver.speeds), study.objective, tuple(study.constraints),
            setup or study.vehicle.tyre_setup(), kind, measure, study.vehicle.roll_setup()) + ((geometry,) if geometry is not None else ())


def vehicle_inputs(setup: TyreSetup) -> tuple:
    """The graph's vehicle inputs: VEHICLE_INPUTS, and the setup's design columns (two-track, roll)."""
    return VEHICLE_INPUTS + nonlinear.design_fields(setup)


def _input_name(key: str) -> str:
    return "steer_gain" if key == "steer" else key  # "steer" names the output (the steering input)


@dataclass
class Graph:
    """(vehicle, maneuver parameters) -> outputs of a study under one maneuver kind and measure."""

    function: ca.Function
    kind: str
    measure: str
    n_axles: int
    speeds: tuple
    objective: Objective  # the resolved Objective (axles, speed weights)
    constraints: tuple  # the study's Constraint list, in the order of the ``metrics`` output
    setup: TyreSetup | None = None  # its TyreSetup (the two-track model's design columns are inputs too)
    roll: RollSetup | None = None  # the study's RollSetup when the setup has none: its roll_stiffness is an input (the roll metrics)

    @classmethod
    def build(cls, study: Study, kind: str, measure: str, setup: TyreSetup | None = None, caches: Caches | None = None,
              schedule: str | tuple[str, ...] = "robust") -> Graph:
        """The graph of ``study`` under ``kind`` and ``measure``; built once for each distinct key in ``caches``
        (``optim.runtime._caches``; None: built here, not shared).

        The graph depends on the vehicle only through its number of axles and tyre setup (the
        numbers are inputs), so every study sharing speeds, objective, constraints, tyres, kind
        and measure shares one graph (variants, separate studies in a process, tests).
        ``setup``: other tyres than the study's (``Problem.nlp_graph``: linear ones). ``schedule``: the
        saturating tyres' Newton schedule (``models.nonlinear.SCHEDULES``; the sweep's first pass: a fast
        schedule per speed, ``models.nonlinear.graded_schedule``).
        """
        if caches is None:
            return cls._build(study, kind, measure, setup, None, schedule)
        key = graph_key(study, kind, measure, setup) + (() if schedule == "robust" else (schedule,))
        return caches.graphs.get(key, lambda: cls._build(study, kind, measure, setup, caches, schedule))

    @classmethod
    def _build(cls, study: Study, kind: str, measure: str, setup: TyreSetup | None, caches: Caches | None,
               schedule: str | tuple[str, ...] = "robust") -> Graph:
        n, speeds = study.vehicle.n_axles, tuple(study.maneuver.speeds)
        setup = setup or study.vehicle.tyre_setup()
        sym, columns, roll, out = cls._outputs(study, kind, setup, caches, schedule)
        out = {**out, "objective": MEASURES[measure].value(measured_sums(measure, out, study.objective))}
        names_in = list(columns + MANEUVER_INPUTS)
        names_out = list(OUTPUTS + ("axle_wear", "friction_work", "axle_friction_work") + PER_SPEED + SCALARS + ("metrics",))
        f = ca.Function(f"study_{kind}_{measure}", [sym[k] for k in names_in], [out[k] for k in names_out],
                        [_input_name(k) for k in names_in], names_out)
        return cls(f, kind, measure, n, speeds, study.objective, tuple(study.constraints), setup, roll)

    @classmethod
    def _outputs(cls, study: Study, kind: str, setup: TyreSetup, caches: Caches | None,
                 schedule: str | tuple[str, ...] = "robust") -> tuple:
        """The graph's symbols and its outputs but the objective: the same expressions under every measure,
        so the graphs of one study's measures (its comparison rows) share them, built once per owner."""
        if caches is None:
            return cls._symbolic(study, kind, setup, schedule)
        key = ("outputs",) + graph_key(study, kind, None, setup) + (() if schedule == "robust" else (schedule,))
        return caches.graphs.get(key, lambda: cls._symbolic(study, kind, setup, schedule))

    @staticmethod
    def _symbolic(study: Study, kind: str, setup: TyreSetup, schedule: str | tuple[str, ...] = "robust") -> tuple:
        n, speeds = study.vehicle.n_axles, tuple(study.maneuver.speeds)
        columns = vehicle_inputs(setup)
        # other tyres than the study's (linear, no roll model) still take the roll metrics of the study's roll model
        roll = study.vehicle.roll_setup() if setup.roll is None else None
        if roll is not None:
            columns += nonlinear.ROLL_FIELDS
        sym = {k: ca.SX.sym(k, n) for k in VEHICLE_INPUTS[:4] + columns[len(VEHICLE_INPUTS):]}
        sym.update({k: ca.SX.sym(k) for k in VEHICLE_INPUTS[4:]})
        sym["value"] = ca.SX.sym("value", 1, len(speeds))
        sym["abrasion"], sym["distance"] = ca.SX.sym("abrasion"), ca.SX.sym("distance")
        p = VehicleParams(**{k: sym[k] for k in columns})
        out = dict(evaluate(p, kind, sym["value"], speeds, sym["abrasion"], sym["distance"], setup, schedule))
        out["axle_wear"] = ca.mtimes(out["wear"], ca.DM(list(study.objective.speed_weights)))
        out["friction_work"] = -out["lateral_forces"] * out["slip_angles"]  # J/m per axle (C alpha^2 if linear)
        out["axle_friction_work"] = ca.mtimes(out["friction_work"], ca.DM(list(study.objective.speed_weights)))
        out["yaw_rate_gain"] = ca.horzcat(*[METRICS["yaw_rate_gain"].value(p, v) for v in speeds])
        out["understeer_gradient"] = METRICS["understeer_gradient"].value(p)
        out["equivalent_wheelbase"] = METRICS["equivalent_wheelbase"].value(p)
        C0, C1, _, D0, D1 = stiffness_moments(p)
        out["authority"] = C0 * D1 - C1 * D0  # > 0: steering turns the vehicle the way it is steered
        out["metrics"] = ca.vertcat(*[metric_expr(p, c.metric, c.speed, study.vehicle) for c in study.constraints]) if study.constraints else ca.SX(0, 1)
        return sym, columns, roll, out

    def __call__(self, p: VehicleParams, value: float | ArrayLike | ca.SX, abrasion: float | ca.SX = 1.0,
                 distance: float | ca.SX = 1.0) -> dict:
        """Outputs at vehicle ``p`` (numbers or casadi symbols); ``value`` one number or one per speed."""
        value = ca.repmat(value, 1, len(self.speeds)) if ca.SX(value).numel() == 1 else value
        args = {_input_name(k): getattr(p, k) for k in VEHICLE_INPUTS}
        if self.setup is not None:
            args.update(zip(nonlinear.design_fields(self.setup), two_track_args(p, self.setup)))
        if self.roll is not None:
            args["roll_stiffness"] = roll_model.stiffness_of(self.roll, getattr(p, "roll_stiffness", None))
        args.update(value=value, abrasion=abrasion, distance=distance)
        return self.function.call(args)


@dataclass
class Problem:
    """A study's design problem as casadi expressions of the design vector ``d``.

    Its parts are built when first asked for, once:

    - the study's graph at the designed vehicle: ``graph``, ``nominal`` (the graph's outputs at
      the study's vehicle, the constraints' references), ``outputs`` (d-expressions),
      ``objective_expr``, ``constraints`` (what feasibility checks, and the epigraph);
    - the NLP that IPOPT solves: ``nlp_f``, ``nlp_t`` (the epigraph variable), ``nlp_constraints``
      (``constraints`` without the rows that others imply: ``implied_rows``) and, for saturating
      tyres (and for the exact kinematics, linear tyres too), the steady states z (2 x n_speeds) as
      variables ``nlp_z`` with the equilibrium equations as equality constraints, and ``z_start``, a
      design's Newton steady states (the NLP's start). For linear tyres on the small-angle model the
      NLP is the graph's (closed form), ``nlp_z`` None.

    A saturating-tyre NLP never needs the graph's unrolled Newton: its handling constraints depend
    on the vehicle alone, so they come from the linear-tyre graph of the same study (``nlp_graph``,
    the same expressions), and its start from the Newton iteration alone
    (``models.nonlinear.branch_function``). An IPOPT optimum then costs a few times the linear one.
    """

    study: Study
    maneuver: Maneuver
    measure: str
    d: ca.SX
    baseline: np.ndarray
    x0: np.ndarray
    _cache: dict = field(default_factory=dict, repr=False)
    caches: Caches = field(default_factory=Caches, repr=False, compare=False)  # its owner's graphs and solvers

    @property
    def saturating(self) -> bool:
        """Saturating tyres and design variables: the NLP takes the steady states as variables."""
        return self._once("saturating", lambda: bool(self.study.variables) and not self.study.vehicle.tyre_setup().closed_form)

    @property
    def maneuver_params(self) -> tuple:
        return self.maneuver.value, self.maneuver.abrasion, self.maneuver.distance

    # ------------------------------------------------------------ the study's graph
    @property
    def graph(self) -> Graph:
        return self._once("graph", lambda: Graph.build(self.study, self.maneuver.kind, self.measure,
                                                                  caches=self.caches))

    @property
    def nominal(self) -> dict:
        return self._once("nominal", lambda: self.graph(self.study.vehicle.params(), *self.maneuver_params))

    def _design(self) -> dict:
        """The graph at the designed vehicle: outputs, objective, NLP objective, epigraph, constraints."""
        return self._once("design", lambda: _graph_parts(self.study, self.measure, self.graph, self.d,
                                                         self.study.vehicle.params(), self.maneuver_params,
                                                         self.nominal))

    @property
    def outputs(self) -> dict:
        """The graph's outputs at the designed vehicle (d-expressions)."""
        return self._design()["out"]

    @property
    def objective_expr(self) -> ca.SX:
        return self._cache.get("objective_expr", self.outputs["objective"])

    @property
    def constraints(self) -> list:
        return self._design()["constraints"]

    # ------------------------------------------------------------ the NLP
    @property
    def nlp_graph(self) -> Graph:
        """The graph the NLP's handling constraints come from: the study's, or for saturating tyres
        the linear-tyre graph of the same study (those constraints depend on the vehicle alone)."""
        if not self.saturating:
            return self.graph
        setup = linear_setup(self.study.vehicle.n_axles)
        return self._once("nlp_graph", lambda: Graph.build(self.study, self.maneuver.kind, self.measure, setup,
                                                                         self.caches))

    @property
    def nlp_nominal(self) -> dict:
        """``nlp_graph`` at the study's vehicle: the NLP constraints' references and divisors."""
        if not self.saturating:
            return self.nominal
        return self._once("nlp_nominal", lambda: self.nlp_graph(self.study.vehicle.params(), *self.maneuver_params))

    def _nlp(self) -> dict:
        def make() -> dict:
            if not self.saturating:
                design = self._design()
                return {"nlp_f": design["nlp_f"], "nlp_t": design["nlp_t"], "nlp_z": None,
                        "nlp_constraints": implied_rows(design["constraints"], self.maneuver),
                        "z_start": None, "state_objective": None}
            parts = _graph_parts(self.study, self.measure, self.nlp_graph, self.d, self.study.vehicle.params(),
                                 self.maneuver_params, self.nlp_nominal)
            states = state_formulation(self.study, self.maneuver, self.measure, parts["p"],
                                       parts["constraints"], self.study.vehicle.tyre_setup(), self.maneuver_params)
            states["z_start"] = branch_start(self.study, self.maneuver)
            states["state_objective"] = ca.Function("state_objective", [self.d, states["nlp_z"]], [states["objective"]])
            return states
        return self._once("nlp", make)

    @property
    def nlp_f(self) -> ca.SX:
        return self._nlp()["nlp_f"]

    @property
    def nlp_t(self) -> ca.SX:
        return self._nlp()["nlp_t"]

    @property
    def nlp_z(self) -> ca.SX | None:
        return self._nlp()["nlp_z"]

    @property
    def nlp_constraints(self) -> list:
        return self._nlp()["nlp_constraints"]

    @property
    def z_start(self) -> ca.Function | None:
        return self._nlp()["z_start"]

    def objective_at(self, d: ArrayLike) -> float:
        """The objective of design ``d`` (a number); for saturating tyres from its Newton steady states
        and the NLP's own expressions, without the unrolled graph (the same operations)."""
        d = np.asarray(d, float)
        if not self.saturating:
            return float(self.objective_function()(d))
        return float(self._nlp()["state_objective"](d, self._nlp()["z_start"](d)))

    @property
    def variables(self) -> tuple[Variable, ...]:
        return self.study.variables

    @property
    def lower(self) -> np.ndarray:
        return np.array([v.bounds[0] for v in self.variables], float)

    @property
    def upper(self) -> np.ndarray:
        return np.array([v.bounds[1] for v in self.variables], float)

    def _once(self, key: str, make: Callable[[], T]) -> T:
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    def objective_function(self) -> ca.Function:
        """d -> objective value (the true measure, max included); built once per problem."""
        return self._once("objective", lambda: ca.Function("objective", [self.d], [self.objective_expr]))

    def outputs_function(self) -> ca.Function:
        """d -> steady-state outputs over the speeds (per-axle outputs n_axles x n_speeds); built once."""
        return self._once("outputs", lambda: ca.Function("outputs", [self.d], [self.outputs[k] for k in OUTPUTS], ["d"], list(OUTPUTS)))

    # ------------------------------------------------------------ feasibility: one definition
    @property
    def checked(self) -> list:
        """The constraints feasibility checks: all but the epigraph (an NLP device, not a limit)."""
        return [c for c in self.constraints if c.kind != "epigraph"]

    @property
    def g(self) -> ca.SX:
        """The checked constraints' values, stacked (each divided by its ``scale``)."""
        cons = self.checked
        return ca.vertcat(*[c.expr for c in cons]) if cons else ca.SX(0, 1)

    @property
    def g_labels(self) -> list[str]:
        return [f"{c.label}[{j}]" if c.expr.numel() > 1 else c.label for c in self.checked for j in range(c.expr.numel())]

    @property
    def g_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self._once("g_bounds", self._g_bounds)  # asked once per trial and per design checked

    def _g_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        cons = self.checked
        if not cons:
            return np.zeros(0), np.zeros(0)
        lower = np.concatenate([np.full(c.expr.numel(), c.lower, float) for c in cons])
        upper = np.concatenate([np.full(c.expr.numel(), c.upper, float) for c in cons])
        lower.flags.writeable = upper.flags.writeable = False  # shared by every caller
        return lower, upper

    def check_function(self) -> ca.Function:
        """d -> (objective, g, stability margin at every speed): what feasibility and a trial need; built once."""
        return self._once("check", lambda: ca.Function(
            "check", [self.d], [self.objective_expr, self.g, ca.vec(self.outputs["stability_margin"])],
            ["d"], ["objective", "g", "margin"]))

    def violations(self, g: ArrayLike) -> np.ndarray:
        """``violations`` of constraint values ``g`` against this problem's bounds."""
        return violations(g, *self.g_bounds)

    def feasible(self, g: ArrayLike, margin: ArrayLike) -> np.ndarray | bool:
        """``feasible`` against this problem's bounds: the one feasibility test of every consumer."""
        return feasible(g, margin, *self.g_bounds)

    def check(self, d: ArrayLike) -> tuple[float, np.ndarray, np.ndarray, bool]:
        """(objective, g, margin, feasible) of one design."""
        f, g, margin = (np.array(v, float).ravel() for v in self.check_function()(np.asarray(d, float)))
        return float(f[0]), g, margin, bool(self.feasible(g, margin))


def friction_constraints(out: dict, setup: TyreSetup, cg_height: float) -> list[NlpConstraint]:
    """A design must keep its steady state at every speed, with a margin (``FRICTION_MARGIN``):
    linear tyres with mu below mu F_N on every axle; saturating tyres away from the fold
    (existence margin det J / det J_linear); no inner side near lifting."""
    out_c = []
    if setup.all_linear and setup.has_friction:
        out_c.append(NlpConstraint("friction", ca.vec(out["axle_utilisation"]), -np.inf, 1 - FRICTION_MARGIN, "friction"))
    if not setup.all_linear:
        out_c.append(NlpConstraint("steady_state", ca.vec(out["existence_margin"]), FRICTION_MARGIN, np.inf, "friction"))
    if cg_height > 0:
        out_c.append(NlpConstraint("wheel_lift", ca.vec(out["lift_margin"]), FRICTION_MARGIN, np.inf, "friction"))
    return out_c


def end_speeds(maneuver: Maneuver) -> tuple | None:
    """The speeds (indices) that bound the lateral acceleration on a fixed path, or None elsewhere."""
    if maneuver.kind != "fixed_path" or len(maneuver.speeds) < 3:
        return None
    v2 = np.square(maneuver.speeds)
    return tuple(sorted({int(np.argmin(v2)), int(np.argmax(v2))}))


def implied_rows(constraints: list[NlpConstraint], maneuver: Maneuver, exact: bool = False) -> list[NlpConstraint]:
    """``constraints`` for the NLP, without the rows that the others imply exactly.

    On a fixed path of radius R every speed's lateral acceleration a_y = V^2/R is a number, the
    same for every design, and two constraints are then decided at the lowest and highest a_y:

    - ``friction`` (linear tyres): the steady state is linear in (M a_y, 0) at fixed R, so each
      slip angle is affine in a_y and each axle's use |C alpha| / (mu F_N) convex in a_y: its
      largest value over the speeds is at one of the two ends;
    - ``wheel_lift``: each side's load F_N/2 +- share M a_y h / T is affine in a_y, so the margin
      (their minimum over sides and axles, over F_N/2) is concave in a_y: its smallest is at an end.
      With the static roll model it is the rollover margin, which falls as |a_y| grows
      (``models.roll.state``; ``tests/models/test_roll.py``): its smallest is at the fastest speed.

    On the exact kinematics (``exact``) the slip angles are not affine in a_y: every ``friction`` row
    is kept. The others' rows are dropped (``elements`` keeps the rows left, for reports). IPOPT then
    carries about 16 constraints instead of 257 at 50 speeds: the same feasible set, a solve about
    half the time (``tests/optim/test_problem_nlp.py`` checks the claim on random designs).
    """
    ends = end_speeds(maneuver)
    if ends is None:
        return list(constraints)
    out = []
    for c in constraints:
        if c.label == "wheel_lift" or (c.label == "friction" and not exact):
            per = c.expr.numel() // len(maneuver.speeds)  # rows per speed (vec of n_axles x n_speeds)
            rows = [k * per + i for k in ends for i in range(per)]
            c = replace(c, expr=c.expr[rows], elements=tuple(rows))
        out.append(c)
    return out


def constraint_divisors(study: Study, base: dict) -> np.ndarray:
    """What ``checked_constraints`` divides each constraint by, so that IPOPT sees numbers near 1: the
    size of each study constraint's value at the study's vehicle (``base``: the graph there), then,
    with design variables, the baseline's stability margin at the top speed and its steer authority."""
    out = [abs(float(base["metrics"][k])) or 1.0 for k in range(len(study.constraints))]
    if study.variables:
        top = int(np.argmax(study.maneuver.speeds))
        out += [float(base["stability_margin"][top]), float(base["authority"])]
    return np.array(out, float)


def lock_constraints(vehicle: Vehicle, p: VehicleParams, steer: ca.SX) -> list[NlpConstraint]:
    """Each steered axle's inner road-wheel angle within its lock at every speed (``optim.core._steering_lock.lock_rows``):
    an optimum must be drivable."""
    return [NlpConstraint(label, expr, lower, upper, "lock") for label, expr, lower, upper in lock_rows(vehicle, p, steer)]


def checked_constraints(study: Study, out: dict, p: VehicleParams, base: dict, divisors: ca.SX | None = None,
                        base_load: ca.SX | None = None) -> list[NlpConstraint]:
    """The design's constraints but the epigraph, from graph outputs ``out`` at the designed vehicle ``p``.

    Bounds and scales come from ``base``, the graph at the study's vehicle, so the constraints of the
    same design at another maneuver parameter (the sweep's radii) keep the same bounds. ``divisors``
    and ``base_load``: symbols standing for ``constraint_divisors`` and the study's axle loads in the
    expressions (the parametric NLP, ``parametric_nlp``); default: those numbers.
    """
    sizes = constraint_divisors(study, base)
    div = sizes if divisors is None else divisors
    constraints = []
    for k, c in enumerate(study.constraints):
        expr, ref = out["metrics"][k], float(base["metrics"][k])
        lo, hi = -np.inf, np.inf
        if c.min is not None:
            lo = c.min
        if c.max is not None:
            hi = c.max
        if c.max_rel_change is not None:
            lo = max(lo, ref - c.max_rel_change * abs(ref))
            hi = min(hi, ref + c.max_rel_change * abs(ref))
        scale = float(sizes[k])
        constraints.append(NlpConstraint(c.label, expr / div[k], lo / scale, hi / scale, scale=scale))
    if study.variables:
        top, n = int(np.argmax(study.maneuver.speeds)), len(study.constraints)
        constraints.append(NlpConstraint("stability_margin", out["stability_margin"][top] / div[n], STABILITY_FLOOR, np.inf, "stability"))
        # steering must keep turning the vehicle the same way (yaw gain numerator)
        constraints.append(NlpConstraint("steer_authority", out["authority"] / div[n + 1], STABILITY_FLOOR, np.inf, "stability"))
        constraints += friction_constraints(out, study.vehicle.tyre_setup(), study.vehicle.cg_height)
        constraints += lock_constraints(study.vehicle, p, out["steer"])
        if any(KINDS[v.kind].GEOMETRIC for v in study.variables):
            loads0 = ca.DM(np.array(study.vehicle.params().load).ravel()) if base_load is None else base_load
            constraints.append(NlpConstraint("axle_loads", p.load / loads0, LOAD_FLOOR, np.inf, "load"))
    return constraints


def build_problem(study: Study, kind: str | None = None, measure: str | None = None, caches: Caches | None = None) -> Problem:
    """The study's problem, optionally under another maneuver kind or objective measure (its parts are
    built when first asked for: see ``Problem``). ``caches``: the owner whose graphs and solvers it shares
    (``optim.runtime._caches``; None: its own)."""
    maneuver = study.maneuver.with_kind(kind) if kind else study.maneuver
    return Problem(study=study, maneuver=maneuver, measure=measure or study.objective.measure,
                   d=ca.SX.sym("d", len(study.variables)),
                   baseline=baseline_values(study.vehicle, study.variables),
                   x0=initial_values(study.vehicle, study.variables), caches=caches if caches is not None else Caches())


def _graph_parts(study: Study, measure: str, graph: Graph, d: ca.SX, vehicle_params: VehicleParams, maneuver_params: tuple,
                 base: dict, divisors: ca.SX | None = None, weights: ca.SX | None = None) -> dict:
    """``graph`` at the design ``d`` on a vehicle of numbers ``vehicle_params`` under ``maneuver_params``
    (value, abrasion, distance): numbers for a ``Problem``, casadi symbols for the ``parametric_nlp``.
    Gives the designed vehicle ``p``, the outputs, the NLP objective and epigraph variable, and the
    constraints (``checked_constraints`` and the epigraph)."""
    p = design_params(study.vehicle, study.variables, d, base=vehicle_params)
    out = graph(p, *maneuver_params)
    f_nlp, t, g_epi = MEASURES[measure].nlp(measured_sums(measure, out, study.objective, weights))
    constraints = checked_constraints(study, out, p, base, divisors, None if divisors is None else vehicle_params.load)
    if t.numel():
        constraints.append(NlpConstraint("epigraph", g_epi, 0.0, np.inf, "epigraph"))
    return {"p": p, "out": out, "nlp_f": f_nlp, "nlp_t": t, "constraints": constraints}


def state_formulation(study: Study, maneuver: Maneuver, measure: str, p: VehicleParams, constraints: list[NlpConstraint],
                      setup: TyreSetup, maneuver_params: tuple | None = None, weights: ca.SX | None = None) -> dict:
    """The NLP of a saturating-tyre problem with the steady states as variables (see ``Problem``).

    The objective and the friction constraints are those of the states z; the equilibrium equations
    r(z, d) = 0 hold them to steady states. Cheaper for IPOPT than differentiating the unrolled
    Newton twice, and a design that loses its steady state is simply infeasible. ``constraints``:
    the design's constraints, of which the vehicle's own (handling, stability, loads) are kept.
    ``objective``: the true measure (max included) at the states.
    """
    n = len(maneuver.speeds)
    value, abrasion, distance = maneuver_params or (maneuver.value, maneuver.abrasion, maneuver.distance)
    z = ca.SX.sym("z", 2, n)
    so = state_evaluate(p, maneuver.kind, value, maneuver.speeds, z, abrasion, distance, setup)
    sums = measured_sums(measure, so, study.objective, weights)
    f_nlp, t, g_epi = MEASURES[measure].nlp(sums)
    on_path = maneuver.kind in ("fixed_path", "route")  # the states z = (beta, delta): the lock at their steering input
    nlp_cons = [c for c in constraints if c.kind not in ("friction", "epigraph") and not (on_path and c.kind == "lock")]
    nlp_cons.append(NlpConstraint("steady_state_equations", ca.vec(so["equations"]), 0.0, 0.0, "state"))
    if on_path:
        nlp_cons += lock_constraints(study.vehicle, p, z[1, :])
    nlp_cons += implied_rows(friction_constraints(so, setup, study.vehicle.cg_height), maneuver, setup.exact)
    if t.numel():
        nlp_cons.append(NlpConstraint("epigraph", g_epi, 0.0, np.inf, "epigraph"))
    return {"nlp_f": f_nlp, "nlp_t": t, "nlp_z": ca.vec(z), "nlp_constraints": nlp_cons,
            "objective": MEASURES[measure].value(sums)}


def branch_start(study: Study, maneuver: Maneuver) -> ca.Function:
    """d -> the designed vehicle's Newton steady states at every speed (2 x n_speeds, stacked like
    ``ca.vec(z)``): the unrolled graph's own iteration (``models.nonlinear.branch_function``), called
    as one node, so building it costs no copy of the unrolled Newton."""
    setup, n = study.vehicle.tyre_setup(), len(maneuver.speeds)
    d = ca.SX.sym("d", len(study.variables))
    p = design_params(study.vehicle, study.variables, d)
    design = ca.Function("designed_vehicle", [d], [getattr(p, k) for k in vehicle_inputs(setup)])
    dm = ca.MX.sym("d", d.numel())
    value = ca.DM(maneuver.value)
    value = ca.repmat(value, 1, n) if value.numel() == 1 else ca.reshape(value, 1, n)
    z = nonlinear.branch_function(setup, maneuver.kind).map(n)(*design(dm), ca.DM(list(maneuver.speeds)).T, value)
    return ca.Function("z_start", [dm], [ca.vec(z)])


@dataclass
class ParametricNlp:
    """The NLP of every problem of one structure (``nlp_key``), with the numbers as casadi parameters.

    ``x`` = (d, epigraph t, steady states z) as in the problem's own NLP; ``p`` = the vehicle's numbers
    (``VEHICLE_INPUTS``), the maneuver's (value per speed, abrasion, distance), the constraints'
    divisors (``constraint_divisors``), the objective's scale and the measure's axle weights
    (``optim.objectives.axle_weights``); ``nlp_parameters(problem)`` gives their values for one problem.
    Constraints are in the order of the problem's NLP constraints, so its bounds and labels apply. One
    nlpsol of it serves the compare rows (every measure of one NLP form under one kind), variants, tyre
    models and starts that share the structure (``optim.solvers._ipopt``).
    """

    x: ca.SX
    p: ca.SX
    f: ca.SX
    g: list  # one SX per NLP constraint


def nlp_key(problem: Problem) -> tuple:
    """The structure of a problem's NLP: its graph's but the measure, the measure's NLP form (sum or
    epigraph; its sums are parameters, ``optim.objectives.axle_weights``), the design variables' kinds
    and axles, the rear group the geometric ones move (problems with equal keys differ only in numbers)."""

    study = problem.study
    vehicle = study.vehicle
    variables = tuple((v.kind, vehicle.index(v.axle) if v.axle is not None else None) for v in study.variables)
    return (graph_key(study, problem.maneuver.kind, None), MEASURES[problem.measure].nlp, variables,
            tuple(rear_group(vehicle)), lock_key(vehicle))


def parametric_nlp(problem: Problem) -> ParametricNlp:
    """The NLP of ``problem``'s structure with symbols for every number (see ``ParametricNlp``)."""
    study, maneuver = problem.study, problem.maneuver
    n, n_speeds = study.vehicle.n_axles, len(maneuver.speeds)
    sym = {k: ca.SX.sym(k, n) for k in VEHICLE_INPUTS[:4]}
    sym.update({k: ca.SX.sym(k) for k in VEHICLE_INPUTS[4:]})
    value, abrasion, distance = ca.SX.sym("value", 1, n_speeds), ca.SX.sym("abrasion"), ca.SX.sym("distance")
    divisors = ca.SX.sym("divisors", len(constraint_divisors(study, problem.nlp_nominal)))
    f_scale = ca.SX.sym("f_scale")
    weights = ca.SX.sym("axle_weights", len(axle_weights(problem.measure, study.objective)))
    d = ca.SX.sym("d", len(study.variables))
    parts = _graph_parts(study, problem.measure, problem.nlp_graph, d, VehicleParams(**sym), (value, abrasion, distance),
                         problem.nlp_nominal, divisors, weights)
    f_nlp, t, cons, z = parts["nlp_f"], parts["nlp_t"], implied_rows(parts["constraints"], maneuver), ca.SX(0, 1)
    if problem.saturating:
        states = state_formulation(study, maneuver, problem.measure, parts["p"], cons, study.vehicle.tyre_setup(),
                                   (value, abrasion, distance), weights)
        f_nlp, t, cons, z = states["nlp_f"], states["nlp_t"], states["nlp_constraints"], states["nlp_z"]
    p = ca.vertcat(*[ca.vec(sym[k]) for k in VEHICLE_INPUTS], ca.vec(value), abrasion, distance, divisors, f_scale,
                   weights)
    # numbers no longer fold into constants, so the graph repeats itself: common subexpressions
    # merged, it has about half the operations (and its derivatives, that nlpsol builds, too)
    f, *g = ca.cse([f_nlp * f_scale] + [c.expr for c in cons])
    return ParametricNlp(x=ca.vertcat(d, t, z), p=p, f=f, g=g)


def objective_scale(problem: Problem) -> float:
    """1 / the objective at the start, so IPOPT's tolerances mean the same for every study (1 if not positive)."""
    f0 = problem.objective_at(problem.x0)
    return 1.0 / f0 if np.isfinite(f0) and f0 > 0 else 1.0


def nlp_parameters(problem: Problem) -> np.ndarray:
    """The values of ``ParametricNlp.p`` for ``problem``; computed once per problem."""
    def make() -> np.ndarray:
        study, maneuver = problem.study, problem.maneuver
        v = study.vehicle.params()
        value = np.broadcast_to(np.array(ca.DM(maneuver.value), float).ravel(), (len(maneuver.speeds),))
        parts: list[ArrayLike] = [np.array(ca.DM(getattr(v, k)), float).ravel() for k in VEHICLE_INPUTS]

        parts += [value, [float(maneuver.abrasion), float(maneuver.distance)],
                  constraint_divisors(study, problem.nlp_nominal), [objective_scale(problem)],
                  axle_weights(problem.measure, study.objective)]
        return np.concatenate([np.asarray(x, float).ravel() for x in parts])
    return problem._once("nlp_parameters", make)


def study_key(study: Study) -> str:
    """The study's content (``optim.runtime._fingerprint``, nothing left out but its name), as a cache key."""
    return digest({"name": study.name, "study": fingerprint_data(study, resumable={})})


def problem_of(study: Study, kind: str | None = None, measure: str | None = None, caches: Caches | None = None) -> Problem:
    """``build_problem`` once per study content, kind and measure in ``caches`` (``optim.runtime._caches``): the stages
    of a run share it (the study's own kind and measure, named or not, are one problem; two loads of one
    file, too). None: a problem of its own, as ``build_problem``."""
    if caches is None:
        return build_problem(study, kind, measure)
    key = (study_key(study), kind or study.maneuver.kind, measure or study.objective.measure)
    return caches.problems.get(key, lambda: build_problem(study, kind, measure, caches))
