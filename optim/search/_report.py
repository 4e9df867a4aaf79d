"""The search's section of report.md, from its typed result (``optim.search._sections.SearchSection``)."""
from __future__ import annotations

import math

from optim.search._sections import Agreement, Candidate, IpoptRun, Resume, SearchSection, Settings, TrialCounts

# the trial counts worth a clause when not zero, and what they say
_COUNTED = (("infeasible", "breaking a handling constraint"),
            ("failed", "without an answer (no steady state or non-finite values; FAIL with the reason)"),
            ("interrupted", "interrupted (FAIL, not counted; re-run with their parameters: {reruns} completed)"),
            ("surplus", "surplus (PRUNED, never evaluated: the count was reached)"),
            ("running", "still RUNNING (other workers)"))


def _fmt(v: float | None, digits: int = 6) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{digits}g}"


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return [_row(header), "|" + "---|" * len(header)] + [_row(r) for r in rows]


def settings_line(s: Settings, complete: int, storage: str, polished: int) -> str:
    return (f"optuna `{s.sampler}` sampler, {complete} COMPLETE trials of {s.trials} asked"
            f" (seed {s.seed if s.seed is not None else 'none'}, {s.workers} worker process{'es' if s.workers > 1 else ''}, "
            f"storage `{storage}`); IPOPT from {s.multistart} {s.spread} starts "
            f"and polishing the {polished} best trials.")


def trials_line(c: TrialCounts) -> str:
    parts = [f"{c.feasible} feasible"]
    parts += [f"{getattr(c, key)} {text.format(reruns=c.reruns)}" for key, text in _COUNTED if getattr(c, key)]
    return "Trials: " + ", ".join(parts) + "."


def stopped_line(s: Settings, complete: int) -> str:
    why = f"the timeout of {s.timeout:g} s" if s.timeout else "too many designs without an answer or the grid sampler's grid"
    return f"The search stopped at {complete} of {s.trials} trials: {why} ended it (`--resume` continues it)."


def resumed_line(r: Resume) -> str:
    return (f"Resumed a stored study of {r.stored_trials} trials: {len(r.marked_failed)} left RUNNING by the "
            f"interrupted run marked FAIL, {len(r.enqueued)} interrupted trials enqueued again with their parameters.")


def candidates_table(candidates: list[Candidate], labels: list[str], unit: str) -> list[str]:
    header = ["source"] + labels + [f"objective [{unit}]", "relative difference", "status", "agrees", "note"]
    return _table(header, [[row.source] + [_fmt(row.design.get(k), 8) for k in labels]
                           + [_fmt(row.objective, 10), f"{row.relative_difference:+.2e}", row.status,
                              "yes" if row.agrees else "**no**", row.note] for row in candidates])


def agreement_lines(a: Agreement, grid: bool) -> list[str]:
    """The rule, and whether the candidates agree by it (``grid``: a dense grid, else a dense sample)."""
    lines = [f"Local results (IPOPT) agree when within {a.tolerance:g} relative of the reported optimum; sampled "
             "points (optuna trials, grid or sample points) cannot reach it exactly and agree when none is better than it by more "
             f"than {a.tolerance:g} relative (and the grid's best point lies within one grid step of it).", ""]
    if a.agree:
        what = "no IPOPT start, optuna trial or " + ("grid point" if grid else "point of the dense Sobol sample")
        lines.append(f"**All agree**: {what} found a better design than the reported optimum (beyond {a.tolerance:g} relative).")
    else:
        lines.append("**They disagree beyond the tolerance:**")
        lines += [f"- {i}" for i in a.issues]
    if not a.core_is_best:
        lines += ["", "The core's optimum (IPOPT from the baseline) is **not** the best design found; use the reported optimum above."]
    return lines


def runs_table(multistart: list[IpoptRun], polish: list[IpoptRun], labels: list[str], unit: str) -> list[str]:
    """Every IPOPT run of the search: its start, its result, its status."""
    named = [(f"multistart {i + 1}", r) for i, r in enumerate(multistart)] + [(f"polish of trial {r.trial}", r) for r in polish]
    head = ["run", "start"] + labels + [f"objective [{unit}]", "status", "iterations", "feasible"]
    return _table(head, [[name, ", ".join(_fmt(v, 4) for v in r.x0)] + [_fmt(v, 8) for v in r.x]
                         + [_fmt(r.fun, 10), r.status, str(r.iterations), "yes" if r.feasible else "no"] for name, r in named])


def markdown(data: SearchSection, labels: list[str], unit: str) -> str:
    """report.md's ``## Global search``; ``unit``: the objective's."""
    s, c, best = data.settings, data.trial_counts, data.best
    lines = ["## Global search", "", settings_line(s, c.complete, data.storage, len(data.polish)), "", trials_line(c)]
    if c.complete < s.trials:
        lines += ["", stopped_line(s, c.complete)]
    if data.resume.resumed:
        lines += ["", resumed_line(data.resume)]
    lines += ["", f"**Reported optimum** ({best.source}): " + ", ".join(f"{k} = {_fmt(v, 8)}" for k, v in best.design.items())
              + f", objective {_fmt(best.objective, 10)} {unit}.", ""]
    lines += candidates_table(data.candidates, labels, unit) + [""]
    lines += agreement_lines(data.agreement, data.grid is not None)
    if data.multistart or data.polish:
        lines += ["", "Every IPOPT run of the search:", ""] + runs_table(data.multistart, data.polish, labels, unit)
    if data.grid is not None:
        g = data.grid
        lines += ["", f"Dense grid: {g.points_per_variable} points per variable over the bounds, {g.n_feasible} feasible."]
    elif data.sample is not None:
        smp = data.sample
        lines += ["", f"No dense grid for {len(labels)} variables (it is drawn for one or two): instead a scrambled Sobol "
                      f"sample of {smp.points} designs over the bounds, {smp.n_feasible} feasible, evaluated in one vectorised call."]
    lines += ["", "![optuna trial history and dense grid](search.png)"]
    return "\n".join(lines)
