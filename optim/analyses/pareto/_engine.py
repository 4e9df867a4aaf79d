"""Wear against handling: an optuna multi-objective search over the study's design variables.

The two objectives, both minimised:

1. the study's wear objective [N m] (``Problem.objective_function``);
2. ``|m(d) - m0| / |m0| * 100`` [%], the size of the relative change of a
   handling metric from the baseline: the understeer gradient K or the
   yaw-rate gain at one speed (``optim.metrics``). The signed change is kept
   with each trial (``handling_change_signed``) so the plot shows which way
   the handling moves.

The study's constraints (handling limits, stability margin, steer authority,
axle loads: the problem graph's ``g``) enter through optuna's constraints
support (``Trial.set_constraint``, feasible when <= 0: the problem's relative
violations less ``optim.problem.FEASIBILITY_TOL``, so optuna and
``Problem.feasible`` agree): the front holds feasible designs only. A design whose values are not finite is a failed trial with the
reason in its user attributes. The baseline and the single-objective optimum
are enqueued as the first trials, so the front is never worse than either.
Storage: optuna's in-memory storage. ``front_search`` runs it for a study and
returns its typed section (``optim.analyses.pareto._sections``).
"""
from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import casadi as ca
import numpy as np
import optuna
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState

from optim.analyses.pareto._constraint import one_value
from optim.analyses.pareto._sections import FrontDesign, ParetoPoint, ParetoSection, ParetoTrial
from optim.core._design import design_params
from optim.problem import FEASIBILITY_TOL, metric_expr
from optim.runtime._deadline import Stopped
from optim.runtime._progress import bar as progress_bar

if TYPE_CHECKING:
    from optuna import Study
    from optuna.distributions import BaseDistribution
    from optuna.trial import FrozenTrial

    from models.vehicle import Vehicle
    from optim.analyses.pareto._spec import ParetoSpec
    from optim.problem import Problem
    from optim.schema import CoreSpec

HANDLING = {"understeer_gradient_change": "understeer_gradient", "yaw_rate_gain_change": "yaw_rate_gain"}


@dataclass
class ParetoFunctions:
    """d -> (wear [N m], handling change [%], constraint values g, stability margin at each speed)."""

    f: ca.Function
    labels: list  # constraint labels, one per entry of g
    metric_baseline: float
    problem: Problem

    def violations(self, g: np.ndarray) -> np.ndarray:
        """optuna's constraint values (<= 0 feasible): the problem's relative violations less its tolerance."""
        return self.problem.violations(g) - FEASIBILITY_TOL


def pareto_functions(problem: Problem, handling: str, speed: float | None = None) -> ParetoFunctions:
    """Casadi function of the design for both objectives and the problem's constraint values."""
    metric = HANDLING[handling]
    study = problem.study
    p = design_params(study.vehicle, problem.variables, problem.d)
    m0 = float(metric_expr(study.vehicle.params(), metric, speed, study.vehicle))
    change = 100.0 * (metric_expr(p, metric, speed, study.vehicle) - m0) / abs(m0)  # signed: the front minimises its size
    f = ca.Function("pareto", [problem.d], [problem.objective_expr, change, problem.g, ca.vec(problem.outputs["stability_margin"])],
                    ["d"], ["wear", "handling_change", "g", "margin"])
    return ParetoFunctions(f, problem.g_labels, m0, problem)


def make_sampler(name: str, seed: int | None = None, n_variables: int = 1) -> optuna.samplers.BaseSampler:

    if name == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed, population_size=max(20, 10 * n_variables))
    if name == "motpe":
        return optuna.samplers.TPESampler(seed=seed, multivariate=True, n_startup_trials=max(10, 5 * n_variables))
    raise KeyError(name)


def search(problem: Problem, handling: str, speed: float | None = None, trials: int = 300, sampler: str = "nsga2", seed: int | None = None,
           enqueue: Sequence[np.ndarray] = (), progress: bool = True, timeout_s: float | None = None) -> tuple[Study, ParetoFunctions]:
    """Run the multi-objective search; return (optuna Study, ParetoFunctions). ``timeout_s``: no trial starts
    after that many seconds (the trials done stand; the section says how many ran)."""

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    funcs = pareto_functions(problem, handling, speed)
    labels = [v.label for v in problem.variables]
    dists: dict[str, BaseDistribution] = {lab: FloatDistribution(*v.bounds) for lab, v in zip(labels, problem.variables)}
    st = optuna.create_study(directions=["minimize", "minimize"],
                             sampler=make_sampler(sampler, seed, len(labels)),
                             storage=optuna.storages.InMemoryStorage())
    for d in enqueue:
        st.enqueue_trial({lab: float(np.clip(x, *v.bounds)) for lab, x, v in zip(labels, d, problem.variables)})
    deadline = time.monotonic() + timeout_s if timeout_s is not None else None
    for _ in progress_bar(range(trials), desc="pareto trials", unit="trial", disable=not progress, leave=False):
        if deadline is not None and time.monotonic() > deadline:
            break
        trial = st.ask(dists)
        d = np.array([trial.params[lab] for lab in labels])
        wear, change, g, margin = (np.array(v, float).ravel() for v in funcs.f(d))
        values = [float(wear[0]), abs(float(change[0]))]
        if not (np.all(np.isfinite(values)) and np.all(np.isfinite(g))):
            trial.set_user_attr("reason", "non-finite wear, handling or constraint value (no steady state?)")
            st.tell(trial, state=TrialState.FAIL)
            continue
        if funcs.labels:  # one value to optuna, meaning what the rows mean to it (optim.analyses.pareto._constraint)
            trial.set_constraint("violation", one_value(funcs.violations(g)))
        trial.set_user_attr("feasible", bool(problem.feasible(g, margin)))
        trial.set_user_attr("handling_change_signed", float(change[0]))
        st.tell(trial, values)
    return st, funcs


def is_feasible(trial: FrozenTrial) -> bool:
    """A completed trial the problem counts feasible (``Problem.feasible``; optuna counts the same)."""
    return trial.values is not None and bool(trial.user_attrs.get("feasible", False))


def trials_of(st: Study, labels: Sequence[str]) -> list[ParetoTrial]:
    """Every trial of the search, in order: its objectives and feasibility, or why it failed."""
    trials = []
    for t in st.get_trials(deepcopy=False):  # read only: optuna's deep copy of 300 trials costs 0.15 s
        design = cast("dict[str, float]", {k: t.params.get(k) for k in labels})  # every asked trial has its parameters
        if t.values is not None:
            trials.append(ParetoTrial(t.number, t.state.name, design, wear=t.values[0], handling_change_percent=t.values[1],
                                      handling_change_signed_percent=t.user_attrs["handling_change_signed"],
                                      feasible=is_feasible(t)))
        else:
            trials.append(ParetoTrial(t.number, t.state.name, design, reason=t.user_attrs.get("reason", "")))
    return trials


def front_of(st: Study, labels: Sequence[str]) -> list[FrozenTrial]:
    """optuna's best trials, each design once, sorted by handling change, then wear."""
    front, seen = [], set()
    for t in sorted(st.best_trials, key=lambda t: t.number):  # samplers repeat designs: keep each once
        key = tuple(t.params[k] for k in labels)
        if key not in seen:
            seen.add(key)
            front.append(t)
    front.sort(key=lambda t: (t.values[1], t.values[0]))
    return front


def front_search(problem: Problem, spec: ParetoSpec, seed: int, optimum: np.ndarray | None,
                 speed_weights: Sequence[float]) -> ParetoSection:
    """The block's search on the study's problem, from the baseline and the single-objective optimum
    (``optimum``: its design vector, where the study has one), as the stage's typed section."""
    speed = spec.speed_kmh / 3.6 if spec.speed_kmh else None
    enqueue = [problem.baseline] + ([optimum] if optimum is not None else [])
    st, funcs = search(problem, spec.handling, speed, spec.trials, spec.sampler, seed, enqueue, timeout_s=spec.timeout_s)
    labels = [v.label for v in problem.variables]
    trials = trials_of(st, labels)
    front = front_of(st, labels)
    outputs, weights = problem.outputs_function(), np.array(speed_weights)

    def axle_wear(params: dict[str, float]) -> list[float]:  # each axle's speed-weighted wear: the web report shows it on hover
        return (np.array(outputs.call({"d": np.array([params[k] for k in labels])})["wear"]) @ weights).tolist()

    def point(d: np.ndarray | list[float]) -> ParetoPoint:
        wear, change = (float(np.array(v).ravel()[0]) for v in funcs.f(np.asarray(d, float))[:2])
        return ParetoPoint(wear, abs(change), change)

    return ParetoSection(
        handling=spec.handling, speed=speed, sampler=spec.sampler, seed=seed, storage="in-memory",
        metric_baseline=funcs.metric_baseline, n_trials=len(trials),
        n_complete=sum(r.state == "COMPLETE" for r in trials), n_failed=sum(r.state == "FAIL" for r in trials),
        n_infeasible=sum(r.feasible is False for r in trials), baseline=point(problem.baseline),
        front=[FrontDesign(t.number, dict(t.params), t.values[0], t.values[1], t.user_attrs["handling_change_signed"],
                           axle_wear(t.params)) for t in front],
        trials=trials,
        optimum=point(optimum) if optimum is not None else None,
        stopped=Stopped(spec.timeout_s, len(trials), spec.trials, "trials") if len(trials) < spec.trials else None)


def validate(spec: CoreSpec, vehicle: Vehicle) -> list:
    """Semantic checks of the ``pareto`` block: [(dotted location, message)]."""
    block = getattr(spec, "pareto", None)
    if block is None:
        return []
    errors = []
    if spec.design is None:
        errors.append((("pareto",), "the multi-objective search needs a design block"))
    return errors
