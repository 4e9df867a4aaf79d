"""The Pareto stage's report text, from its typed section (``ParetoSection``)."""
from __future__ import annotations

from collections.abc import Sequence

from optim.analyses.pareto._sections import ParetoSection
from optim.objectives import MEASURES
from optim.objectives import label as measure_label

TABLE_ROWS = 15  # front designs in the report's table; results.json holds them all
LABELS = {"understeer_gradient_change": "understeer gradient", "yaw_rate_gain_change": "yaw-rate gain"}


def handling_label(data: ParetoSection, signed: bool = False) -> str:
    """The handling objective's axis label: its size (what the front minimises) or its signed change."""
    at = f" at {data.speed * 3.6:g} km/h" if data.speed else ""
    if signed:
        return f"change of {LABELS[data.handling]}{at} from baseline [%]"
    return f"|change of {LABELS[data.handling]}{at}| from baseline [%]"


def markdown(data: ParetoSection, labels: Sequence[str], measure: str) -> str:
    """The report's section: the search, the front (thinned to ``TABLE_ROWS``), the baseline and the optimum.
    ``labels``: the study's design variables; ``measure``: its wear objective's measure."""
    lines = [
        "## Wear against handling",
        f"optuna multi-objective search (`{data.sampler}`, seed {data.seed}, {data.storage} storage): "
        f"minimise the `{measure}` wear ({measure_label(measure)}) and {handling_label(data)}; baseline "
        f"{LABELS[data.handling]} {data.metric_baseline:.6g} (SI). {data.n_trials} trials: {data.n_complete} complete "
        f"({data.n_infeasible} outside the study's constraints), {data.n_failed} failed. The baseline and the "
        "single-objective optimum are enqueued as the first trials; the front holds feasible designs only.",
        *(["", data.stopped.sentence("the search ran")] if data.stopped else []),
        "",
        "![Pareto front: wear against handling change](pareto_front.png)",
        "",
        f"Pareto front ({len(data.front)} designs):",
        "",
        "| trial | " + " | ".join(labels) + f" | wear [{MEASURES[measure].UNIT}] | handling change [%] (signed) |",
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
