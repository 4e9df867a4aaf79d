"""Stage ``pareto``: wear against handling (optuna NSGA-II or multi-objective TPE).

Study block::

    pareto: {handling: understeer_gradient_change | yaw_rate_gain_change,
             speed_kmh: 60,          # yaw_rate_gain_change only
             trials: 300, sampler: nsga2 | motpe, seed: 1}

The block's seed (default 1) makes the run repeatable; the CLI's ``--seed``
(``ctx.options.seed``, where given) takes precedence.
See ``optim._pareto``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal, cast

import numpy as np
from pydantic import model_validator

from optim import _plots as plots
from optim._deadline import Stopped
from optim._pareto import is_feasible, search, validate
from optim.objectives import MEASURES
from optim.objectives import label as measure_label
from optim.problem import problem_of
from optim.results import Section, StageResult
from optim.schema import Count, Real, Seed, Strict

if TYPE_CHECKING:
    from optim.results import SolveResult
    from optim.schema import CoreSpec
    from optim.stages import RunContext
    from optim.study import Study


class ParetoSpec(Strict):
    """Multi-objective search: wear against the relative change of a handling metric from the baseline."""

    handling: Literal["understeer_gradient_change", "yaw_rate_gain_change"]
    speed_kmh: Real("speed_kmh") | None = None
    trials: Count("trials") = 300
    timeout_s: Real("timeout") = 3600.0  # no trial starts after this long (the trials done stand)
    sampler: Literal["nsga2", "motpe"] = "nsga2"
    seed: Seed = 1  # the CLI's --seed, where given, takes precedence

    @model_validator(mode="after")
    def _speed(self) -> ParetoSpec:
        if self.handling == "yaw_rate_gain_change" and self.speed_kmh is None:
            raise ValueError("yaw_rate_gain_change needs speed_kmh")
        if self.handling != "yaw_rate_gain_change" and self.speed_kmh is not None:
            raise ValueError(f"speed_kmh is only for yaw_rate_gain_change (handling is {self.handling})")
        return self


KEY = "pareto"
BLOCK = ParetoSpec
TABLE_ROWS = 15
LABELS = {"understeer_gradient_change": "understeer gradient", "yaw_rate_gain_change": "yaw-rate gain"}


def applies(study: Study) -> bool:
    return study.block(KEY) is not None and bool(study.variables)


@dataclass(frozen=True)
class ParetoPoint(Section):
    """A design's two objectives: wear [N m] and the handling change from the baseline [%] (its size and signed)."""

    wear: float
    handling_change_percent: float
    handling_change_signed_percent: float


@dataclass(frozen=True)
class FrontDesign(Section):
    """A design on the Pareto front (feasible only), with each axle's speed-weighted wear [N m]."""

    number: int
    design: dict[str, float]  # label -> value (SI): a map, its keys the study's design variables
    wear: float
    handling_change_percent: float
    handling_change_signed_percent: float
    axle_wear: list[float]


@dataclass(frozen=True)
class ParetoTrial(Section):
    """One optuna trial: its objectives and feasibility when it finished, else why it failed."""

    number: int
    state: str
    design: dict[str, float]  # label -> value (SI)
    wear: float | None = None
    handling_change_percent: float | None = None
    handling_change_signed_percent: float | None = None
    feasible: bool | None = None
    reason: str | None = None
    OPTIONAL = ("wear", "handling_change_percent", "handling_change_signed_percent", "feasible", "reason")


@dataclass(frozen=True)
class ParetoSection(Section):
    """results.json ``pareto``: the multi-objective search, its front and every trial."""

    handling: str  # understeer_gradient_change | yaw_rate_gain_change
    speed: float | None  # m/s, for the yaw-rate gain
    sampler: str
    seed: int
    storage: str
    metric_baseline: float  # the handling metric of the baseline (SI)
    n_trials: int
    n_complete: int
    n_failed: int
    n_infeasible: int
    baseline: ParetoPoint
    front: list[FrontDesign]  # sorted by handling change, then wear
    trials: list[ParetoTrial]
    optimum: ParetoPoint | None = None  # the single-objective optimum, with a design block
    stopped: Stopped | None = None  # timeout_s ended the search: the trials run of those asked
    OPTIONAL = ("optimum", "stopped")


SECTION = ParetoSection


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    spec: ParetoSpec = study.block(KEY)
    speed = spec.speed_kmh / 3.6 if spec.speed_kmh else None
    seed = spec.seed if ctx.options.seed is None else ctx.options.seed
    problem = problem_of(study, caches=ctx.caches)
    enqueue = [problem.baseline]
    if core.optimum is not None:
        enqueue.append(np.array(core.optimum.solver.x))
    st, funcs = search(problem, spec.handling, speed, spec.trials, spec.sampler, seed, enqueue, timeout_s=spec.timeout_s)
    labels = [v.label for v in problem.variables]
    trials = []
    for t in st.get_trials(deepcopy=False):  # read only: optuna's deep copy of 300 trials costs 0.15 s
        design = cast("dict[str, float]", {k: t.params.get(k) for k in labels})  # every asked trial has its parameters
        if t.values is not None:
            trials.append(ParetoTrial(t.number, t.state.name, design, wear=t.values[0], handling_change_percent=t.values[1],
                                      handling_change_signed_percent=t.user_attrs["handling_change_signed"],
                                      feasible=is_feasible(t)))
        else:
            trials.append(ParetoTrial(t.number, t.state.name, design, reason=t.user_attrs.get("reason", "")))
    front, seen = [], set()
    for t in sorted(st.best_trials, key=lambda t: t.number):  # samplers repeat designs: keep each once
        key = tuple(t.params[k] for k in labels)
        if key not in seen:
            seen.add(key)
            front.append(t)
    front.sort(key=lambda t: (t.values[1], t.values[0]))
    outputs, weights = problem.outputs_function(), np.array(study.objective.speed_weights)

    def axle_wear(params: dict[str, float]) -> list[float]:  # each axle's speed-weighted wear: the web report shows it on hover
        return (np.array(outputs.call({"d": np.array([params[k] for k in labels])})["wear"]) @ weights).tolist()

    def point(d: np.ndarray | list[float]) -> ParetoPoint:
        wear, change = (float(np.array(v).ravel()[0]) for v in funcs.f(np.asarray(d, float))[:2])
        return ParetoPoint(wear, abs(change), change)

    data = ParetoSection(
        handling=spec.handling, speed=speed, sampler=spec.sampler, seed=seed, storage="in-memory",
        metric_baseline=funcs.metric_baseline, n_trials=len(trials),
        n_complete=sum(r.state == "COMPLETE" for r in trials), n_failed=sum(r.state == "FAIL" for r in trials),
        n_infeasible=sum(r.feasible is False for r in trials), baseline=point(problem.baseline),
        front=[FrontDesign(t.number, dict(t.params), t.values[0], t.values[1], t.user_attrs["handling_change_signed"],
                           axle_wear(t.params)) for t in front],
        trials=trials,
        optimum=point(core.optimum.solver.x) if core.optimum is not None else None,
        stopped=Stopped(spec.timeout_s, len(trials), spec.trials, "trials") if len(trials) < spec.trials else None)
    return StageResult(KEY, data=data, markdown=_markdown(study, data), figures={"pareto_front.png": _figure(study, data)})


def _label(data: ParetoSection, signed: bool = False) -> str:
    at = f" at {data.speed * 3.6:g} km/h" if data.speed else ""
    if signed:
        return f"change of {LABELS[data.handling]}{at} from baseline [%]"
    return f"|change of {LABELS[data.handling]}{at}| from baseline [%]"


def _figure(study: Study, data: ParetoSection) -> bytes:
    # the front minimises the size of the handling change; the plot shows which way it goes
    pts = [(r.wear, r.handling_change_signed_percent) for r in data.trials if r.feasible]
    infeasible = [(r.wear, r.handling_change_signed_percent) for r in data.trials if r.feasible is False]
    front = [(r.wear, r.handling_change_signed_percent) for r in data.front]
    marks = {"baseline": (data.baseline.handling_change_signed_percent, data.baseline.wear)}
    if data.optimum is not None:
        marks["single-objective optimum (IPOPT)"] = (data.optimum.handling_change_signed_percent, data.optimum.wear)
    return plots.pareto_front(pts, front, marks, _label(data, signed=True), f"{study.name}: wear against handling", infeasible)


def _markdown(study: Study, data: ParetoSection) -> str:
    labels = [v.label for v in study.variables]
    lines = [
        "## Wear against handling",
        f"optuna multi-objective search (`{data.sampler}`, seed {data.seed}, {data.storage} storage): "
        f"minimise the `{study.objective.measure}` wear ({measure_label(study.objective.measure)}) and {_label(data)}; baseline "
        f"{LABELS[data.handling]} {data.metric_baseline:.6g} (SI). {data.n_trials} trials: {data.n_complete} complete "
        f"({data.n_infeasible} outside the study's constraints), {data.n_failed} failed. The baseline and the "
        "single-objective optimum are enqueued as the first trials; the front holds feasible designs only.",
        *(["", data.stopped.sentence("the search ran")] if data.stopped else []),
        "",
        "![Pareto front: wear against handling change](pareto_front.png)",
        "",
        f"Pareto front ({len(data.front)} designs):",
        "",
        "| trial | " + " | ".join(labels) + f" | wear [{MEASURES[study.objective.measure].UNIT}] | handling change [%] (signed) |",
        "|" + "---|" * (len(labels) + 3),
    ]
    rows = data.front
    if len(rows) > TABLE_ROWS:  # thin evenly, keep both ends
        keep = sorted({round(i * (len(rows) - 1) / (TABLE_ROWS - 1)) for i in range(TABLE_ROWS)})
        rows = [rows[i] for i in keep]
        lines.insert(-2, f"({len(rows)} of the {len(data.front)} front designs, evenly spread; all in results.json)")
        lines.insert(-2, "")
    for r in rows:
        lines.append(f"| {r.number} | " + " | ".join(f"{r.design[k]:.6g}" for k in labels)
                     + f" | {r.wear:.6g} | {r.handling_change_signed_percent:+.4g} |")
    b = data.baseline
    lines += ["", f"Baseline: wear {b.wear:.6g} N m, change 0 %."]
    if data.optimum is not None:
        o = data.optimum
        lines.append(f"Single-objective optimum: wear {o.wear:.6g} N m, handling change {o.handling_change_signed_percent:+.4g} %.")
    return "\n".join(lines)


def check(study: Study) -> list:
    """Semantic checks of this stage's block: [(dotted location, message)] (called by optim.pipeline)."""
    return validate(cast("CoreSpec", study.config), study.vehicle)  # a loaded study has its validated input
