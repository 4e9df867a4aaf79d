"""The search's interactive figures in report.html (plotly), from results.json: the optuna trials with the
best so far and, for one variable, the dense grid with the candidates."""
from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from optim.reporting._colours import COLOURS  # the same colour for an axle as in report.md's PNGs
from optim.web._figures import _section, design_text, figure, layout, trace

if TYPE_CHECKING:
    from optim.search._sections import Candidate, DenseGrid, SearchSection, Trial


def history(res: dict, folder: Path | None = None) -> list[dict]:
    srch = cast("SearchSection", _section(res, "search"))
    trials = srch.trials
    best_f = srch.best.objective
    fig = figure()
    groups: dict[str, list[Trial]] = {"feasible": [], "breaks a constraint": [], "no answer": []}
    def answered(t: Trial) -> bool:  # a number: nan in memory is null in results.json
        return isinstance(t.value, (int, float)) and math.isfinite(t.value)

    for t in trials:
        if not answered(t):
            groups["no answer"].append(t)
        else:
            groups["feasible" if t.feasible else "breaks a constraint"].append(t)
    finite = [cast(float, t.value) for t in groups["feasible"] + groups["breaks a constraint"]]  # answered
    top = max(finite) if finite else best_f
    for k, (name, ts) in enumerate(groups.items()):
        if not ts:
            continue
        y = [t.value if name != "no answer" else top for t in ts]
        text = [f"trial {t.number} ({t.state})<br>" + design_text(t.params) + (f"<br>{t.reason}" if t.reason else "")
                for t in ts]
        fig["data"].append(trace("scatter", x=[t.number for t in ts], y=y, mode="markers", name=f"trial: {name}",
                                 marker=dict(size=6, color=[COLOURS[0], "#999999", COLOURS[1]][k],
                                             symbol=["circle", "x", "triangle-down"][k]),
                                 text=text, hovertemplate="%{text}<br>objective %{y:.6g} N m<extra></extra>"))
    n = [t.number for t in trials]
    vals = [t.value if t.feasible and answered(t) else math.inf for t in trials]
    order = np.argsort(n, kind="stable")
    best = np.minimum.accumulate(np.asarray(vals, float)[order])
    shown = np.isfinite(best)
    fig["data"].append(trace("scatter", x=np.asarray(n)[order][shown], y=best[shown], mode="lines",
                             name="best so far", line=dict(color=COLOURS[1], width=2, shape="hv"), hoverinfo="skip"))
    fig["data"].append(trace("scatter", x=[min(n, default=0), max(n, default=1)], y=[best_f, best_f], mode="lines",
                             name=f"reported optimum {best_f:.6g}", line=dict(color="black", dash="dash"), hoverinfo="skip"))
    if finite:  # the valley, not the worst trials' spread
        hi = float(np.percentile(finite, 90))
        fig["layout"]["yaxis"] = dict(range=[best_f - 0.05 * (hi - best_f + 1e-12 * abs(best_f)), hi + 0.05 * (hi - best_f)])
    figs = [layout(fig, f"{res['study']}: optuna trials (hover: the trial's design)", "trial number", "objective [N m]")]
    grid = srch.grid
    if grid is not None and len(grid.variables) == 1:
        figs.append(_grid(res, grid, srch.candidates))
    return figs


def _grid(res: dict, grid: DenseGrid, candidates: list[Candidate]) -> dict:
    var, unit = grid.variables[0], grid.units[0]
    x = np.asarray(grid.axes[0], float)
    g = np.asarray(grid.objective, float)
    feas = np.asarray(grid.feasible, bool)
    fig = figure(trace("scatter", x=x, y=np.where(feas, g, np.nan), mode="lines", name=f"dense grid, {x.size} points",
                               line=dict(color=COLOURS[0]),
                               hovertemplate=f"{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m<extra></extra>"))
    if not feas.all():
        fig["data"].append(trace("scatter", x=x, y=np.where(~feas, g, np.nan), mode="lines", name="grid (breaks a constraint)",
                                 line=dict(color="#999999", dash="dot"), hoverinfo="skip"))
    for k, c in enumerate(candidates):
        fig["data"].append(trace("scatter", x=[c.design[var]], y=[c.objective], mode="markers", name=c.source,
                                 marker=dict(size=11 - k, symbol="diamond-open", color=COLOURS[(k + 1) % len(COLOURS)],
                                             line=dict(width=2)),
                                 hovertemplate=f"{c.source}<br>{var} = %{{x:.8g}}<br>objective %{{y:.8g}} N m<extra></extra>"))
    return layout(fig, f"{res['study']}: dense grid and the candidates (zoom in on the valley)", f"{var} [{unit}]",
                   "objective [N m]")
