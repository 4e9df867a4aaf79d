"""Sensitivity of the objective and of each axle's wear to every vehicle parameter.

The parameter vector ``q`` (``parameters``) holds, for the study's vehicle:

- per axle: ``x[axle]`` [m], ``cornering_stiffness[axle]`` [N/rad],
  ``steer[axle]`` [-] (only the steered axles unless ``steer: all``) and
  ``load[axle]`` [N];
- ``mass`` [kg] and ``yaw_inertia`` [kg m^2];
- the study's design variables that are not already one of these
  (``Ld``, ``Lt``, ``wheelbase_scale``, ``cornering_stiffness_scale``;
  ``steer``/``cornering_stiffness`` of an axle are the axle's own parameter);
- with ``maneuver: true`` also the maneuver's ``radius`` [m] (or ``steer_input``
  [rad]), ``abrasion`` Ab [-] and ``distance`` S [m].

``build_model`` maps ``q`` to a ``VehicleParams`` of casadi symbols and feeds it
to the study's problem graph (``optim.problem.Graph``: the same physics,
objective and existence tests as the optimiser), so derivatives are exact. Rules of the mapping:

- **Loads** follow equilibrium. ``load[axle]`` is the axle's *requested*
  static load; the loads the model uses are ``models.vehicle.redistribute_loads``
  of the requested loads at the current axle positions and mass (nearest, in
  relative terms, to the requested ones with sum F_N,i = M g and
  sum x_i F_N,i = 0). For two axles statics fixes the loads, so a ``load``
  parameter has no effect; moving an axle or changing the mass re-derives them.
- The wear index's reference load F_N0 stays the study's (it is a unit of
  the index, not physics), so wear scales with the axle load.
- Design variables enter as the *change* they make to the nominal vehicle
  (``optim.core._design.design_params`` at the variable minus the nominal), added to
  the axle parameters: no parameter shadows another.

Outputs (``output_names``): ``objective`` (the study's measure over the
chosen axles' speed-weighted sums, ``optim.problem.axle_wear_sums``) and every
axle's speed-weighted sum under the same measure: ``wear[axle]`` (the paper's
Eq. 11 index [N m]) under ``total`` and ``max_axle``; ``friction_work[axle]``
[J/m], ``friction_work_per_tyre[axle]`` [J/m] or ``friction_work_per_tread_kg[axle]``
[J/(m kg)] under the physical measures (``optim.objectives.axle_output``).

Three analyses, each a plain function of a ``Model`` (or, for Sobol, of any
vectorised function):

- ``local``: elasticities e = d ln f / d ln q = (q/f) df/dq from the casadi
  Jacobian (per cent change of f per per cent change of q);
- ``one_at_a_time``: f's change [%] when one q moves by each given per cent;
- ``sobol_indices``: first-order S1 and total ST Sobol indices with confidence
  intervals (SALib: Sobol/Saltelli sample, ``sobol.analyze`` without second
  order) over parameter bounds.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import TYPE_CHECKING, cast

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from models.maneuvers import KINDS as MANEUVER_KINDS
from models.vehicle import VehicleParams, redistribute_loads
from optim.core._design import baseline_values, design_params
from optim.objectives import axle_output, every_axle_value
from optim.problem import problem_of
from optim.runtime._deadline import Stopped
from optim.runtime._progress import bar as progress_bar
from optim.variables import KINDS

if TYPE_CHECKING:
    from optim.runtime._caches import Caches
    from optim.runtime._deadline import Deadline
    from optim.study import Study


AXLE_GROUPS = ("x", "cornering_stiffness", "steer", "load")
UNITS = {"x": "m", "cornering_stiffness": "N/rad", "steer": "-", "load": "N", "mass": "kg",
         "yaw_inertia": "kg m^2", "abrasion": "-", "distance": "m"}
CHUNK = 8192  # model evaluations per mapped call


@dataclass(frozen=True)
class Parameter:
    """One entry of q: ``label`` as in results.json, ``group`` (x, cornering_stiffness,
    steer, load, mass, yaw_inertia, design, maneuver), ``nominal`` value in ``unit`` (SI)."""

    label: str
    group: str
    nominal: float
    unit: str
    axle: str | None = None
    index: int | None = None  # axle index, or design-variable index for group "design"


def parameters(study: Study, steer: str = "nonzero", maneuver: bool = False, only: Iterable[str] | None = None) -> list[Parameter]:
    """The parameter vector of ``study`` (see module docstring); ``only``: keep these labels, in q's order."""
    v = study.vehicle
    out = []
    for group in AXLE_GROUPS:
        for i, a in enumerate(v.axles):
            value = getattr(a, group)
            if group == "steer" and steer == "nonzero" and value == 0:
                continue
            out.append(Parameter(f"{group}[{a.name}]", group, float(value), UNITS[group], a.name, i))
    out.append(Parameter("mass", "mass", float(v.mass), UNITS["mass"]))
    out.append(Parameter("yaw_inertia", "yaw_inertia", float(v.yaw_inertia), UNITS["yaw_inertia"]))
    labels = {p.label for p in out}
    base = baseline_values(v, study.variables)
    for j, var in enumerate(study.variables):
        if KINDS[var.kind].AXLE_PARAMETER:
            if var.label not in labels:  # an unsteered axle's steer gain under steer: nonzero
                i = v.index(cast(str, var.axle))  # an axle parameter's kind names its axle
                out.append(Parameter(var.label, var.kind, float(base[j]), UNITS[var.kind], var.axle, i))
                labels.add(var.label)
            continue
        out.append(Parameter(var.label, "design", float(base[j]), KINDS[var.kind].UNIT, None, j))
    if maneuver:
        m = study.maneuver
        kind = MANEUVER_KINDS[m.kind]
        if not kind.STATIONS:  # a route's curvature is its data, one value per station, not a parameter
            out.append(Parameter(kind.PARAMETER, "maneuver", float(m.value), kind.UNIT))
        out += [Parameter("abrasion", "maneuver", float(m.abrasion), UNITS["abrasion"]),
                Parameter("distance", "maneuver", float(m.distance), UNITS["distance"])]
    if only is not None:
        by_label = {p.label: p for p in out}
        out = [by_label[lab] for lab in only]
    return out


@dataclass
class Model:
    """q -> (objective, wear per axle) as one casadi SX graph."""

    parameters: list
    output_names: list
    q: ca.SX
    y: ca.SX  # outputs, column
    existence: ca.SX  # > 0 where the steady state exists at every speed (normalised margins)
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def nominal(self) -> np.ndarray:
        return np.array([p.nominal for p in self.parameters], float)

    @property
    def labels(self) -> list[str]:
        return [p.label for p in self.parameters]

    def function(self) -> ca.Function:
        if "f" not in self._cache:
            self._cache["f"] = ca.Function("sensitivity_model", [self.q], [self.y, self.existence], ["q"], ["y", "existence"])
        return self._cache["f"]

    def jacobian(self, q: ArrayLike | None = None) -> np.ndarray:
        """dy/dq [n_outputs x n_parameters] (SI units), exact, at q (default nominal)."""
        if "J" not in self._cache:
            self._cache["J"] = ca.Function("sensitivity_jacobian", [self.q], [ca.jacobian(self.y, self.q)])
        return np.array(self._cache["J"](self.nominal if q is None else q))

    def evaluate(self, Q: ArrayLike, progress: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Outputs at each row of Q [N x n_parameters]: (Y [N x n_outputs], existence [N]).

        Vectorised: the model Function mapped over chunks of ``CHUNK`` columns.
        """
        Q = np.atleast_2d(np.asarray(Q, float))
        n = Q.shape[0]
        Y = np.empty((n, len(self.output_names)))
        E = np.empty(n)
        starts: Iterable[int] = range(0, n, CHUNK)
        if progress:

            starts = progress_bar(starts, desc="sensitivity", unit="chunk", leave=False)
        for s in starts:
            m = min(CHUNK, n - s)
            key = ("map", m)
            if key not in self._cache:
                self._cache[key] = self.function().map(m)
            y, e = self._cache[key](Q[s:s + m].T)
            Y[s:s + m] = np.array(y).T
            E[s:s + m] = np.array(e).ravel()
        return Y, E

    def __call__(self, Q: ArrayLike) -> np.ndarray:
        """Y of ``evaluate``: the pluggable vectorised function of ``sobol_indices``."""
        return self.evaluate(Q)[0]


def vehicle_params(study: Study, params: Sequence[Parameter], q: ca.SX) -> tuple[VehicleParams, dict]:
    """(VehicleParams, maneuver dict) of parameter vector q (casadi SX) by the module's rules."""
    v = study.vehicle
    base = v.params()
    cols = {k: ca.SX(getattr(base, k)) for k in AXLE_GROUPS}
    scalars = {"mass": ca.SX(base.mass), "yaw_inertia": ca.SX(base.yaw_inertia)}
    value = study.maneuver.value
    man = {"value": ca.SX(value).T if isinstance(value, tuple) else ca.SX(value), "abrasion": ca.SX(study.maneuver.abrasion),
           "distance": ca.SX(study.maneuver.distance)}
    d = ca.SX(baseline_values(v, study.variables)) if study.variables else ca.SX(0, 1)
    for k, par in enumerate(params):
        if par.group in AXLE_GROUPS:
            cols[par.group][par.index] = q[k]
        elif par.group in scalars:
            scalars[par.group] = q[k]
        elif par.group == "design":
            d[par.index] = q[k]
        else:
            man["value" if par.label == MANEUVER_KINDS[study.maneuver.kind].PARAMETER else par.label] = q[k]
    # steer/cornering_stiffness design variables are the axle parameters themselves (not applied twice)
    rest = [j for j, var in enumerate(study.variables) if not KINDS[var.kind].AXLE_PARAMETER]
    roll = None
    two_track = {}  # the two-track design columns (Ackermann fraction, twin spacing): the design's values
    if rest:
        variables = [study.variables[j] for j in rest]
        designed = design_params(v, variables, d[rest])
        for key in ("x", "cornering_stiffness", "steer"):
            cols[key] = cols[key] + (getattr(designed, key) - ca.SX(getattr(base, key)))
        roll = designed.roll_stiffness  # the roll model's design column (roll_stiffness variables)
        two_track = {k: getattr(designed, k) for k in ("ackermann", "twin_spacing") if getattr(designed, k) is not None}
    load = redistribute_loads(scalars["mass"], cols["x"], cols["load"])
    p = VehicleParams(x=cols["x"], cornering_stiffness=cols["cornering_stiffness"], steer=cols["steer"], load=load,
                      mass=scalars["mass"], yaw_inertia=scalars["yaw_inertia"], reference_load=base.reference_load,
                      roll_stiffness=roll, **two_track)
    return p, man


def build_model(study: Study, params: Sequence[Parameter], caches: Caches | None = None) -> Model:
    """The study's objective and per-axle speed-weighted wear as functions of q (the problem's graph, from
    ``caches``: ``optim.runtime._caches``; None: built here)."""
    graph = problem_of(study, caches=caches).graph
    q = ca.SX.sym("q", len(params))
    p, man = vehicle_params(study, params, q)
    out = graph(p, man["value"], man["abrasion"], man["distance"])
    # existence: stability margin at every speed (> 0: the steady state exists and is stable) and the steer
    # authority (> 0: steering still turns the vehicle the same way), each relative to the nominal vehicle's
    nominal_p, nominal_man = vehicle_params(study, params, ca.SX([pp.nominal for pp in params]))
    nominal = graph(_evalf(nominal_p), ca.evalf(nominal_man["value"]))  # one value, or a route's one per station
    margin0, authority0 = np.array(nominal["stability_margin"]), float(nominal["authority"])
    existence = ca.fmin(ca.mmin(out["stability_margin"] / ca.DM(np.abs(margin0))), out["authority"] / authority0)
    # each axle's sum under the study's measure: the Eq. 11 index, or friction work (per tyre, per kg of tread)
    measure = study.objective.measure
    per_axle = every_axle_value(measure, out["axle_wear"], out["axle_friction_work"], study.objective)
    names = ["objective"] + [f"{axle_output(measure)}[{n}]" for n in study.vehicle.axle_names]
    return Model(list(params), names, q, ca.vertcat(out["objective"], per_axle), existence)


def _evalf(p: VehicleParams) -> VehicleParams:

    return replace(p, **{f.name: ca.DM(ca.evalf(getattr(p, f.name))) for f in fields(p) if getattr(p, f.name) is not None})


# ---------------------------------------------------------------- local
def local(model: Model) -> dict:
    """Exact derivatives and elasticities at the nominal parameters.

    ``derivative[output][k]`` = df/dq_k (SI); ``elasticity[output][k]`` =
    (q_k/f) df/dq_k [% per %], None where q_k = 0 or f = 0.
    """
    q0 = model.nominal
    y0 = model(q0[None, :])[0]
    J = model.jacobian(q0)
    deriv, elast = {}, {}
    for i, name in enumerate(model.output_names):
        deriv[name] = J[i].tolist()
        elast[name] = [float(q0[k] * J[i, k] / y0[i]) if q0[k] != 0 and y0[i] != 0 else None for k in range(len(q0))]
    return {"parameters": model.labels, "nominal": q0.tolist(), "outputs": model.output_names,
            "value": y0.tolist(), "derivative": deriv, "elasticity": elast}


# ---------------------------------------------------------------- one at a time
def one_at_a_time(model: Model, percents: Iterable[float]) -> dict:
    """Each parameter with a non-zero nominal moved by each of ``percents`` [%], the others nominal.

    ``change_percent[output][k][j]``: 100 (f/f_0 - 1) for parameter k moved by
    percents[j]; ``exists[k][j]``: whether the steady state exists there.
    """
    q0 = model.nominal
    percents = [float(p) for p in percents]
    moved = [k for k in range(len(q0)) if q0[k] != 0]
    Q = np.tile(q0, (len(moved) * len(percents) + 1, 1))
    for r, (k, pct) in enumerate((k, pct) for k in moved for pct in percents):
        Q[r + 1, k] = q0[k] * (1 + pct / 100)
    Y, E = model.evaluate(Q)
    y0 = Y[0]
    shape = (len(moved), len(percents))
    change = {name: (100 * (Y[1:, i] / y0[i] - 1)).reshape(shape).tolist() for i, name in enumerate(model.output_names)}
    return {"parameters": [model.labels[k] for k in moved], "percents": percents,
            "skipped": [model.labels[k] for k in range(len(q0)) if q0[k] == 0],
            "value": y0.tolist(), "outputs": model.output_names, "change_percent": change,
            "exists": (E[1:] > 0).reshape(shape).tolist()}


# ---------------------------------------------------------------- global
def percent_bounds(params: Sequence[Parameter], percent: float, explicit: dict[str, Sequence[float]] | None = None) -> list[list[float]]:
    """[lo, hi] per parameter: nominal -/+ percent of |nominal|, unless given in ``explicit`` (label -> [lo, hi])."""
    explicit = explicit or {}
    out = []
    for p in params:
        if p.label in explicit:
            out.append([float(b) for b in explicit[p.label]])
        else:
            h = abs(p.nominal) * percent / 100
            out.append([p.nominal - h, p.nominal + h])
    return out


def sobol_indices(func: Callable[[np.ndarray], ArrayLike], names: Sequence[str], bounds: Sequence[Sequence[float]], samples: int,
                  seed: int = 1, output_names: Sequence[str] | None = None, num_resamples: int = 100, conf_level: float = 0.95,
                  check: Callable[[np.ndarray, np.ndarray], None] | None = None, deadline: Deadline | None = None) -> dict:
    """First-order and total Sobol indices of each output of ``func`` over uniform ``bounds``.

    ``func(X) -> Y``: vectorised, X [N x D] -> Y [N x K] (or [N]). Sample:
    SALib's scrambled Sobol/Saltelli design of N = samples (D + 2) points
    (``calc_second_order=False``); analysis ``SALib.analyze.sobol.analyze``
    with bootstrap confidence intervals at ``conf_level``. ``check(X, Y)`` may
    raise on points where the function is not defined. Returns, per output,
    ``S1``, ``S1_conf``, ``ST``, ``ST_conf`` (lists over ``names``).

    ``deadline`` (``optim.runtime._deadline.Deadline``): the sample is evaluated in blocks of whole base
    samples (the D + 2 rows of each, SALib's order) and no block starts past it, the first always
    runs; the indices are then those of the largest power-of-2 prefix of base samples done (a
    balanced Sobol prefix), ``samples`` says how many and ``stopped`` of how many asked.
    """
    from SALib.analyze import sobol as sobol_analyze  # start-up time: SALib loads only when used (python -X importtime)
    from SALib.sample import sobol as sobol_sample  # start-up time: SALib loads only when used (python -X importtime)

    problem = {"num_vars": len(names), "names": list(names), "bounds": [list(map(float, b)) for b in bounds]}
    X = sobol_sample.sample(problem, samples, calc_second_order=False, seed=seed)
    per = len(names) + 2  # rows of one base sample: A, the D mixed rows, B
    step = max(1, CHUNK // per) * per
    parts: list[np.ndarray] = []
    for s in range(0, X.shape[0], step):
        if parts and deadline is not None and deadline.passed():
            break
        Ys = np.asarray(func(X[s:s + step]), float)
        parts.append(Ys[:, None] if Ys.ndim == 1 else Ys)
    Y = np.concatenate(parts)
    done = Y.shape[0] // per
    if done < samples:
        X, Y = X[:(1 << (done.bit_length() - 1)) * per], Y[:(1 << (done.bit_length() - 1)) * per]
    if check is not None:
        check(X, Y)
    output_names = list(output_names) if output_names is not None else [f"y{i}" for i in range(Y.shape[1])]
    out = {"parameters": list(names), "bounds": problem["bounds"], "samples": X.shape[0] // per, "seed": seed,
           "evaluations": int(X.shape[0]), "conf_level": conf_level, "indices": {}}
    if done < samples:
        timeout = cast(float, cast("Deadline", deadline).timeout_s)  # only a deadline with a time limit stops it
        out["stopped"] = Stopped(timeout, X.shape[0] // per, samples, "base samples")
    for i, name in enumerate(output_names):
        res = sobol_analyze.analyze(problem, Y[:, i], calc_second_order=False, num_resamples=num_resamples,
                                    conf_level=conf_level, seed=seed)
        out["indices"][name] = {k: np.asarray(res[k], float).tolist() for k in ("S1", "S1_conf", "ST", "ST_conf")}
    return out


def sobol(model: Model, samples: int, seed: int = 1, bounds_percent: float = 20.0, bounds: dict[str, Sequence[float]] | None = None,
          num_resamples: int = 100, conf_level: float = 0.95, deadline: Deadline | None = None) -> dict:
    """``sobol_indices`` of the model's outputs over its parameters' bounds (``percent_bounds``)."""
    b = percent_bounds(model.parameters, bounds_percent, bounds)
    exists = []
    bar = progress_bar(total=samples * (len(b) + 2), desc="sensitivity", unit="run", leave=False)

    def func(X: np.ndarray) -> np.ndarray:
        Y, E = model.evaluate(X)
        exists.append(E)
        bar.update(len(X))
        return Y

    def check(X: np.ndarray, Y: np.ndarray) -> None:
        E = np.concatenate(exists)[:X.shape[0]]
        bad = int(np.sum(~(E > 0)) + np.sum(~np.isfinite(Y).all(axis=1) & (E > 0)))
        if bad:
            raise NoSteadyState(bad, X.shape[0])

    try:
        return sobol_indices(func, model.labels, b, samples, seed, model.output_names, check=check, num_resamples=num_resamples,
                             conf_level=conf_level, deadline=deadline)
    finally:
        bar.close()


class NoSteadyState(ValueError):
    """Some points of the Sobol design have no steady state (the bounds are too wide)."""

    def __init__(self, bad: int, total: int) -> None:
        self.bad, self.total = bad, total
        super().__init__(f"{bad} of {total} Sobol points have no steady state (vehicle unstable at a study speed)")


# ---------------------------------------------------------------- study-file checks
def validate(study: Study) -> list:
    """Semantic checks of the validated Study's ``sensitivity`` block: list of (dotted location, message)."""
    s = study.block("sensitivity")
    if s is None:
        return []

    names = study.vehicle.axle_names
    ok = tuple(var for var in study.variables if var.axle is None or var.axle in names)  # others reported already
    study = replace(study, variables=ok)
    errors = []
    everything = {p.label: p for p in parameters(study, "all", True)}
    available = {p.label: p for p in parameters(study, s.steer, s.maneuver)}

    def check_label(label: str, loc: tuple) -> bool:
        if label in available:
            return True
        hint = ""
        if label in everything:
            hint = " (enable it with sensitivity.maneuver: true)" if everything[label].group == "maneuver" else \
                " (enable it with sensitivity.steer: all)"
        elif label in KINDS and not KINDS[label].AXLE_PARAMETER:
            hint = " (only the study's design variables are parameters)"
        errors.append((loc, f"unknown parameter '{label}'{hint} (parameters: {', '.join(available)})"))
        return False

    chosen = list(available)
    if s.parameters is not None:
        if not s.parameters:
            errors.append((("sensitivity", "parameters"), "the list of parameters is empty"))
        chosen = [lab for lab in s.parameters if check_label(lab, ("sensitivity", "parameters"))]
        dup = sorted({lab for lab in s.parameters if s.parameters.count(lab) > 1})
        if dup:
            errors.append((("sensitivity", "parameters"), f"repeated: {', '.join(dup)}"))
    for i, pct in enumerate(s.one_at_a_time or []):
        if not -100 < pct < 100 or pct == 0:
            errors.append((("sensitivity", "one_at_a_time", i), f"{pct} % must be non-zero and within (-100, 100)"))
    if s.sobol is not None:
        n = s.sobol.samples
        if n & (n - 1):
            errors.append((("sensitivity", "sobol", "samples"), f"{n} is not a power of 2 (the Sobol sequence needs one, e.g. {1 << n.bit_length()})"))
        if not s.sobol.bounds_percent < 100:
            errors.append((("sensitivity", "sobol", "bounds_percent"), f"{s.sobol.bounds_percent} % would flip signs: use less than 100"))
        for label, b in (s.sobol.bounds or {}).items():
            loc = ("sensitivity", "sobol", "bounds", label)
            if check_label(label, loc):
                if label not in chosen:
                    errors.append((loc, f"'{label}' is not among sensitivity.parameters"))
                if not b[0] < b[1]:
                    errors.append((loc, f"bounds [{b[0]}, {b[1]}] are inverted or empty (need lower < upper)"))
        for label in chosen:
            if available[label].nominal == 0 and label not in (s.sobol.bounds or {}):
                errors.append((("sensitivity", "sobol", "bounds"), f"'{label}' is 0 in the study: percent bounds are empty, give explicit bounds"))
    return errors
