"""The sensitivity stage: local elasticities, one-at-a-time moves and Sobol indices (``optim.stages._sensitivity``
registers it).

Study-file block (``optim.analyses.sensitivity._spec.SensitivitySpec``)::

    sensitivity:
      local: true                          # exact-derivative elasticities
      one_at_a_time: [-20, -10, 10, 20]    # per cent moves of each parameter
      sobol: {samples: 1024, seed: 1, bounds_percent: 20}
      steer: nonzero                       # or all: every axle's steer gain
      maneuver: false                      # also radius/steer input, abrasion, distance
      parameters: [...]                    # optional subset of labels

The engine and the parameter rules are in ``optim.analyses.sensitivity._engine``; everything
is evaluated at the study's vehicle (the baseline design).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from optim.analyses.sensitivity import _engine as sens
from optim.analyses.sensitivity import _plots as plots
from optim.analyses.sensitivity._spec import SensitivitySpec
from optim.inputs._errors import StudyError
from optim.objectives import MEASURES, axle_output, label
from optim.results import Section, StageResult
from optim.runtime._deadline import Deadline, Stopped

if TYPE_CHECKING:
    from collections.abc import Sequence

    from optim.analyses.sensitivity._engine import Model
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

KEY = "sensitivity"
BLOCK = SensitivitySpec
RESUMABLE = ("timeout_s",)  # a time limit says how long to work, not what: no part of the fingerprint


def applies(study: Study) -> bool:
    return study.block(KEY) is not None


def _fmt(v: float, spec: str = "+.3f") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    text = format(v, spec)
    return text.replace("-", "+") if float(text) == 0 else text  # no "-0.000" from round-off


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(str(c) for c in r) + " |" for r in rows])


@dataclass(frozen=True)
class Parameter(Section):
    label: str
    group: str
    nominal: float  # SI
    unit: str


@dataclass(frozen=True)
class MaxAxleNote(Section):
    """For ``max_axle``: the axle that sets the objective and how far below it the next one is."""

    axle: str
    next_axle: str
    gap_percent: float
    note: str


@dataclass(frozen=True)
class LocalElasticities(Section):
    """``optim.analyses.sensitivity._engine.local``: per output, df/dq_k (SI) and (q_k/f) df/dq_k [% per %] over ``parameters``."""

    parameters: list
    nominal: list
    outputs: list
    value: list
    derivative: dict  # output -> per parameter
    elasticity: dict  # output -> per parameter (None where q_k = 0 or f = 0)


@dataclass(frozen=True)
class OneAtATime(Section):
    """``optim.analyses.sensitivity._engine.one_at_a_time``: ``change_percent[output][k][j]`` for parameter k moved by percents[j]."""

    parameters: list  # those moved (non-zero nominal)
    percents: list
    skipped: list  # 0 in the study: not moved
    value: list
    outputs: list
    change_percent: dict
    exists: list  # [k][j]: a steady state there


@dataclass(frozen=True)
class OutputIndices(Section):
    """One output's first-order and total Sobol indices per parameter, with their bootstrap half-widths."""

    S1: list
    S1_conf: list
    ST: list
    ST_conf: list


@dataclass(frozen=True)
class SobolIndices(Section):
    """``optim.analyses.sensitivity._engine.sobol``: per output ``S1``, ``S1_conf``, ``ST``, ``ST_conf`` over ``parameters``."""

    parameters: list
    bounds: list  # [lo, hi] per parameter (SI)
    samples: int
    seed: int
    evaluations: int
    conf_level: float
    indices: dict[str, OutputIndices]  # by output
    stopped: Stopped | None = None  # the time limit ended the sample: ``samples`` of how many asked
    OPTIONAL = ("stopped",)


@dataclass(frozen=True)
class SensitivitySection(Section):
    """results.json ``sensitivity``: at the study's vehicle (baseline design)."""

    parameters: list[Parameter]
    outputs: list  # the objective and each axle's speed-weighted wear
    rules: str
    max_axle: MaxAxleNote | None = None
    local: LocalElasticities | None = None
    one_at_a_time: OneAtATime | None = None
    sobol: SobolIndices | None = None
    OPTIONAL = ("max_axle", "local", "one_at_a_time", "sobol")


def max_axle_note(study: Study, model: Model) -> MaxAxleNote | None:
    """For ``max_axle``: the axle that sets the objective and how far below it the next one is."""

    if MEASURES[study.objective.measure].REDUCE != "max" or len(study.objective.axles) < 2:
        return None
    wear = model(model.nominal[None, :])[0][1:]
    chosen = sorted(study.objective.axles, key=lambda i: -wear[i])
    names = study.vehicle.axle_names
    top, second = chosen[0], chosen[1]
    gap = 100 * (wear[top] - wear[second]) / wear[top]
    note = (f"The objective is the largest chosen axle's value: here `{names[top]}`'s, with `{names[second]}` "
            f"{gap:.1f} % below it. Local elasticities of the objective are `{names[top]}`'s; a move that makes "
            f"another axle the worst one changes the objective at that axle's rate instead (one-at-a-time moves "
            "in both directions can then both raise it).")
    return MaxAxleNote(names[top], names[second], float(gap), note)


SECTION = SensitivitySection


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    spec: SensitivitySpec = study.block(KEY)
    deadline = Deadline(spec.timeout_s)  # the Sobol sample stops at it (the local and one-at-a-time parts are small)
    params = sens.parameters(study, spec.steer, spec.maneuver, spec.parameters)
    model = sens.build_model(study, params, ctx.caches)
    local: LocalElasticities | None = None
    oat: OneAtATime | None = None
    sob: SobolIndices | None = None
    figures, parts = {}, [
        "## Sensitivity",
        f"At the study's vehicle (baseline design), for the objective `{study.objective.measure}` and each axle's "
        f"speed-weighted sum under it (`{axle_output(study.objective.measure)}[axle]`: "
        f"{label(study.objective.measure)}). Loads follow equilibrium (a `load` parameter is the axle's requested load, "
        "redistributed so that sum F_N = M g and sum x F_N = 0); F_N0 stays the study's. "
        f"{len(params)} parameters: " + ", ".join(f"`{p.label}` = {p.nominal:.6g} {p.unit}" for p in params) + ".",
    ]
    kink = max_axle_note(study, model)
    if kink:
        parts.append(kink.note)
    title = f"{study.name}: {study.maneuver.kind}, {study.objective.measure}"
    if spec.local:
        loc = local = LocalElasticities.from_dict(sens.local(model))
        figures["sensitivity_tornado.png"] = plots.tornado(loc, f"{title}: local elasticities")
        order = sorted(range(len(params)), key=lambda k: -abs(loc.elasticity["objective"][k] or 0))
        rows = [[params[k].label] + [_fmt(loc.elasticity[o][k]) for o in model.output_names] for k in order]
        parts += ["### Local elasticities",
                  "Exact derivatives (casadi) as elasticities d ln f / d ln p: the per cent change of f per per cent "
                  "change of the parameter (for x: per cent further from the CG). Sorted by the objective's.",
                  _table(["parameter"] + model.output_names, rows),
                  "![tornado of local elasticities](sensitivity_tornado.png)"]
    pcts = spec.one_at_a_time
    if pcts:
        oat = OneAtATime.from_dict(sens.one_at_a_time(model, pcts))
        figures["sensitivity_one_at_a_time.png"] = plots.one_at_a_time(oat, f"{title}: one parameter at a time")
        rows = []
        for k, lab in enumerate(oat.parameters):
            row = [lab] + [_fmt(c, "+.2f") + ("" if ok else " (no steady state)")
                           for c, ok in zip(oat.change_percent["objective"][k], oat.exists[k])]
            rows.append(row)
        skipped = f" Not moved (0 in the study): {', '.join(oat.skipped)}." if oat.skipped else ""
        parts += ["### One parameter at a time",
                  "Objective change [%] with one parameter moved by each percentage, the others at the study's "
                  "values (per-axle changes in results.json)." + skipped,
                  _table(["parameter"] + [f"{p:+g} %" for p in oat.percents], rows),
                  "![one-at-a-time changes](sensitivity_one_at_a_time.png)"]
    sob_spec = spec.sobol
    if sob_spec is not None:
        bounds: dict[str, Sequence[float]] = {name: list(pair) for name, pair in sob_spec.bounds.items()}
        try:
            raw = sens.sobol(model, sob_spec.samples, sob_spec.seed, sob_spec.bounds_percent,
                             bounds, num_resamples=sob_spec.num_resamples,
                             conf_level=sob_spec.conf_level, deadline=deadline)
        except sens.NoSteadyState as exc:
            raise StudyError(f"{study.source.get('path', 'study')}: sensitivity.sobol: {exc}: narrow "
                             "bounds_percent or give explicit bounds") from None
        sob = SobolIndices.from_dict(raw)
        figures["sensitivity_sobol.png"] = plots.sobol(sob, f"{title}: Sobol indices")
        o = sob.indices["objective"]
        order = sorted(range(len(params)), key=lambda k: -o.ST[k])
        rows = [[params[k].label, f"[{sob.bounds[k][0]:.5g}, {sob.bounds[k][1]:.5g}]",
                 f"{o.S1[k]:.3f} ± {o.S1_conf[k]:.3f}", f"{o.ST[k]:.3f} ± {o.ST_conf[k]:.3f}"] for k in order]
        parts += ["### Sobol indices",
                  f"SALib, uniform over the bounds, N = {sob.samples} ({sob.evaluations} model runs, one "
                  f"vectorised casadi map), seed {sob.seed}, {100 * sob.conf_level:g} % bootstrap intervals. "
                  "S1: share of the objective's variance due to the parameter alone; ST: including its "
                  f"interactions. Sum of S1 = {sum(o.S1):.3f} (1 means no interactions).",
                  *([sob.stopped.sentence("the indices rest on", "The indices are those of this balanced prefix of the Sobol "
                                          "sample; their intervals widen as N falls.")] if sob.stopped else []),
                  _table(["parameter", "bounds (SI)", "S1", "ST"], rows),
                  "![Sobol indices](sensitivity_sobol.png)"]
    data = SensitivitySection(
        parameters=[Parameter(p.label, p.group, p.nominal, p.unit) for p in params], outputs=model.output_names,
        rules="loads re-derived by equilibrium (redistribute_loads of the requested loads); F_N0 fixed; "
              "design variables add their change to the nominal vehicle; at the study's baseline design",
        max_axle=kink, local=local, one_at_a_time=oat, sobol=sob)
    return StageResult(KEY, data=data, markdown="\n\n".join(parts), figures=figures)


def check(study: Study) -> list:
    """Semantic checks of this stage's block: [(dotted location, message)] (called by optim.pipeline)."""
    return sens.validate(study)
