"""The sensitivity's interactive figures in report.html (plotly), from results.json: the tornado of local
elasticities, the one-at-a-time moves and the Sobol indices, each with a menu choosing the output."""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np
from numpy.typing import ArrayLike

from optim.reporting._colours import COLOURS  # the same colour for an axle as in report.md's PNGs
from optim.web._figures import _section, figure, layout, trace, update

if TYPE_CHECKING:
    from optim.analyses.sensitivity._stage import SensitivitySection


def _tornado_bars(names: Sequence[str], values: ArrayLike, title: str, xlabel: str) -> dict:
    order = np.argsort(np.abs(values))
    return trace("bar", x=np.asarray(values)[order], y=np.asarray(names)[order], orientation="h", name=title,
                  marker=dict(color=[COLOURS[1] if v > 0 else COLOURS[0] for v in np.asarray(values)[order]]),
                  hovertemplate="%{y}: %{x:.4g}<extra>" + title + "</extra>")


def _output_menu(fig: dict, outputs: Sequence[str], traces_per_output: int) -> None:
    """A drop-down choosing which output's traces are visible."""
    n = len(outputs) * traces_per_output
    buttons = []
    for j, o in enumerate(outputs):
        vis = [j * traces_per_output <= k < (j + 1) * traces_per_output for k in range(n)]
        buttons.append(dict(label=o, method="update", args=[{"visible": vis}]))
    update(fig["layout"], dict(updatemenus=[dict(buttons=buttons, x=1.0, xanchor="right", y=1.12, yanchor="top",
                                        showactive=True, direction="down")]))


def _with_units(sens: SensitivitySection, labels: Sequence[str]) -> list[str]:
    units = {p.label: p.unit for p in sens.parameters}
    return [f"{n} [{units.get(n, '-')}]" for n in labels]


def _floats(values: Iterable[object]) -> np.ndarray:
    """JSON numbers to floats, anything else (null, "nan") to NaN."""
    return np.array([v if isinstance(v, (int, float)) and not isinstance(v, bool) else np.nan for v in values], float)


def _sensitivity(res: dict) -> SensitivitySection:
    # these figures are drawn for a run with the sensitivity section, which _section builds as the stage's own class
    return cast("SensitivitySection", _section(res, "sensitivity"))


def tornado(res: dict, folder: Path | None = None) -> list[dict]:
    sens = _sensitivity(res)
    loc = sens.local
    if loc is None:  # not asked for
        return []
    names = _with_units(sens, loc.parameters)
    fig = figure()
    for j, o in enumerate(loc.outputs):
        bar = _tornado_bars(names, np.asarray(loc.elasticity[o], float), o, "")
        bar["visible"] = j == 0
        fig["data"].append(bar)
    _output_menu(fig, loc.outputs, 1)
    return [layout(fig, f"{res['study']}: local elasticities (choose the output)",
                    "elasticity d ln f / d ln p [% per %]", "parameter [its unit]", height=120 + 24 * len(names),
                    showlegend=False)]


def one_at_a_time(res: dict, folder: Path | None = None) -> list[dict]:
    sens = _sensitivity(res)
    oat = sens.one_at_a_time
    if oat is None:  # not asked for
        return []
    names = _with_units(sens, oat.parameters)
    outputs = list(oat.change_percent)
    n = len(oat.percents)
    fig = figure()
    for j, o in enumerate(outputs):
        C = np.array([_floats(row) for row in oat.change_percent[o]])  # n_params x n_percents
        if oat.exists:
            C[~np.array(oat.exists, bool)] = np.nan  # no steady state there
        order = np.argsort(np.nanmax(np.abs(np.where(np.isfinite(C), C, 0.0)), axis=1), kind="stable")
        for k, pct in enumerate(oat.percents):
            col = C[order, k]
            fig["data"].append(trace("bar", x=[None if not np.isfinite(v) else v for v in col], y=np.asarray(names)[order],
                                 orientation="h", name=f"parameter {pct:+g} %", visible=j == 0,
                                 marker=dict(color=f"hsl({240 - 240 * k / max(n - 1, 1):.0f},65%,50%)"),
                                 hovertemplate="%{y}" + f" {pct:+g} %: " + "%{x:+.3g} %<extra>" + o + "</extra>"))
    _output_menu(fig, outputs, n)
    return [layout(fig, f"{res['study']}: one parameter at a time (no bar: no steady state; choose the output)",
                    "change of the output [%]", "parameter [its unit]", height=140 + 34 * len(names), barmode="group")]


def sobol(res: dict, folder: Path | None = None) -> list[dict]:
    sens = _sensitivity(res)
    sob = sens.sobol
    if sob is None:  # not asked for
        return []
    names = _with_units(sens, sob.parameters)
    fig = figure()
    outputs = list(sob.indices)
    for j, o in enumerate(outputs):
        ix = sob.indices[o]
        order = np.argsort(np.asarray(ix.ST, float))
        for key, colour in (("S1", COLOURS[0]), ("ST", COLOURS[1])):
            fig["data"].append(trace("bar", x=np.asarray(getattr(ix, key), float)[order], y=np.asarray(names)[order], orientation="h",
                                 name={"S1": "first order S1", "ST": "total ST"}[key], marker=dict(color=colour),
                                 error_x=dict(type="data", array=np.asarray(getattr(ix, key + "_conf"), float)[order]),
                                 visible=j == 0, hovertemplate="%{y}: %{x:.3g}<extra>" + f"{key}, {o}</extra>"))
    _output_menu(fig, outputs, 2)
    return [layout(fig, f"{res['study']}: Sobol indices ({100 * sob.conf_level:g} % confidence bars; choose the output)",
                    "Sobol index [-]", "parameter [its unit]", height=140 + 30 * len(names), barmode="group")]
