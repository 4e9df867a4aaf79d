"""Interactive plotly figures of a run, from results.json.

A builder ``(results, folder) -> [Figure]`` draws a report PNG's interactive twin: ``CORE_FIGURES``
for the core's, and each stage names its own (``optim.stages.registry``, ``STAGES.web_figures()``).
Each reads its sections typed, as report.md does: the core's as ``SolveResult.from_dict``
(``core_result``), a stage's as its own ``Section`` class.
The web report shows those figures where report.md shows the PNG. A PNG without a builder is
embedded as it is.
Every axis has its unit; hover texts give the design of a point.

A figure is a plain dict, the JSON plotly.js reads (``{"data": [traces], "layout": {...}}``), written in the form
plotly.graph_objects validates it to: building graph objects validates every property, 0.3-0.5 s of CPU per page
(more for the sweep's heat maps), for a page whose JSON is the same. tests/optim/web/test_figures.py checks every
builder's dict against plotly.graph_objects' validation of it, so the two cannot drift apart.
"""
from __future__ import annotations

from dataclasses import fields
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar, cast

import numpy as np

from optim.reporting._colours import COLOURS  # the same colour for an axle as in report.md's PNGs
from optim.results import Evaluation, Section, SolveResult
from optim.stages import section_type
from optim.study import Maneuver  # noqa: F401 - SolveResult's maneuver, which from_dict resolves from optim.study

if TYPE_CHECKING:
    from optim.analyses.bound._sections import BoundSection


FONT = dict(family="sans-serif", size=13)
T = TypeVar("T")
_CORE_KEYS = frozenset(f.name for f in fields(SolveResult))


def figure(*traces: dict) -> dict:
    """A figure of ``traces`` (each a ``trace``), its layout still empty."""
    return {"data": list(traces), "layout": {}}


def trace(kind: str, **props: object) -> dict:
    """A trace of plotly.js type ``kind`` ("scatter", "bar", "heatmap"): nested properties as dicts
    (``marker=dict(color=...)``, not ``marker_color``), arrays as lists or numpy arrays."""
    return {"type": kind, **props}


def update(target: dict, changes: dict) -> dict:
    """``changes`` merged into ``target`` as plotly's ``update_layout`` does: nested dicts key by key, anything else
    replaced; None removes the key."""
    for k, v in changes.items():
        if v is None:
            target.pop(k, None)
        elif isinstance(v, dict):
            if not isinstance(target.get(k), dict):
                target[k] = {}
            update(target[k], v)
        else:
            target[k] = v
    return target


def subplots(rows: int, cols: int, titles: list[str], horizontal_spacing: float = 0.2,
             vertical_spacing: float = 0.3, shared_xaxes: bool = False, shared_yaxes: bool = False) -> dict:
    """An empty grid of plots, as ``plotly.subplots.make_subplots`` lays it out (its domains and its titles as
    annotations; the test compares the two). Plot ``n`` (row-major from the top left, from 1) has axes ``x{n}`` and
    ``y{n}`` (``x`` and ``y`` for the first): ``cell(cols, row, col)``."""
    width = (1.0 - horizontal_spacing * (cols - 1)) / cols
    height = (1.0 - vertical_spacing * (rows - 1)) / rows
    lay: dict = {}
    notes = []
    for r in range(rows):
        for c in range(cols):
            n = r * cols + c + 1
            x0, y0 = c * (width + horizontal_spacing), (rows - 1 - r) * (height + vertical_spacing)
            xd, yd = [x0, min(x0 + width, 1.0)], [y0, min(y0 + height, 1.0)]
            sfx = "" if n == 1 else str(n)
            lay[f"xaxis{sfx}"] = {"anchor": f"y{sfx}", "domain": xd}
            lay[f"yaxis{sfx}"] = {"anchor": f"x{sfx}", "domain": yd}
            if n <= len(titles) and titles[n - 1]:
                notes.append({"font": {"size": 16}, "showarrow": False, "text": titles[n - 1], "x": sum(xd) / 2.0,
                              "xanchor": "center", "xref": "paper", "y": yd[1], "yanchor": "bottom", "yref": "paper"})
    for r in range(rows):
        for c in range(cols):
            sfx = "" if r * cols + c == 0 else str(r * cols + c + 1)
            if shared_xaxes and r < rows - 1:  # each column's x axes follow its bottom plot's, labelled there only
                bottom = (rows - 1) * cols + c + 1
                lay[f"xaxis{sfx}"].update(matches=f"x{'' if bottom == 1 else bottom}", showticklabels=False)
            if shared_yaxes and c > 0:  # each row's y axes follow its first plot's, labelled there only
                first = r * cols + 1
                lay[f"yaxis{sfx}"].update(matches=f"y{'' if first == 1 else first}", showticklabels=False)
    if notes:
        lay["annotations"] = notes
    return {"data": [], "layout": lay}


def cell(cols: int, row: int, col: int) -> dict:
    """The axes of the plot in ``row``, ``col`` (from 1) of a ``subplots`` grid ``cols`` wide, as a trace names them."""
    n = (row - 1) * cols + col
    sfx = "" if n == 1 else str(n)
    return {"xaxis": f"x{sfx}", "yaxis": f"y{sfx}"}


def axis(fig: dict, letter: str, row: int, col: int, cols: int) -> dict:
    """The layout of the ``letter`` ("x" or "y") axis of the plot in ``row``, ``col`` of a ``subplots`` grid."""
    return fig["layout"][letter + "axis" + cell(cols, row, col)[letter + "axis"][1:]]


def layout(fig: dict, title: str, x: str, y: str, **kw: object) -> dict:
    # plotly's "none" template and a few axis settings: a full template (plotly_white) costs a deep copy per figure
    axis = dict(showgrid=True, gridcolor="#e6e6e6", zeroline=True, zerolinecolor="#c8c8c8", linecolor="#999999",
                ticks="outside", tickcolor="#999999", automargin=True)
    fig["layout"]["template"] = {"data": {"scatter": [{"type": "scatter"}]}}  # "none", as plotly.graph_objects writes it
    update(fig["layout"], dict(title=dict(text=title, font=dict(size=15)), xaxis=dict(title=dict(text=x), **axis),
                               yaxis=dict(title=dict(text=y), **axis), font=FONT, paper_bgcolor="white",
                               plot_bgcolor="white", margin=dict(l=70, r=30, t=60, b=60), height=kw.pop("height", 460),
                               legend=dict(font=dict(size=11)), hovermode="closest", **kw))
    return fig


def _section(res: dict, key: str) -> Section | None:
    """A stage's results.json section as its typed result (None where the run has no such section): the stage's
    own ``Section`` class, which the key names (the builders cast to it)."""

    return section_type(key).from_dict(res[key]) if res.get(key) is not None else None


def design_text(design: dict) -> str:
    return "<br>".join(f"{k} = {v:.6g}" for k, v in design.items())


def core_result(res: dict) -> SolveResult:
    """The core's sections of results.json as the typed ``SolveResult`` (``from_dict``), as report.md reads them."""
    return SolveResult.from_dict({k: v for k, v in res.items() if k in _CORE_KEYS})


def _given(value: T | None, key: str) -> T:
    """``value``, which results.json's ``key`` holds; a KeyError naming it when the file has none (the page
    then shows the PNG and says why)."""
    if value is None:
        raise KeyError(key)
    return value


def _cases(core: SolveResult) -> list[tuple[str, str, Evaluation]]:
    """(case, line dash, its evaluation): the baseline dashed, the optimum solid where there is one."""
    out = [("baseline", "dash", core.baseline)]
    if core.optimum is not None:
        out.append(("optimum", "solid", core.optimum.evaluation))
    return out


def wear_vs_speed(res: dict, folder: Path | None = None) -> list[dict]:
    core = core_result(res)
    names = _given(core.baseline.axles, "baseline.axles")
    kmh = [v * 3.6 for v in core.maneuver.speeds]
    fig = figure()
    for case, dash, ev in _cases(core):
        wear = np.asarray(ev.wear, float)  # n_speeds x n_axles
        for i, n in enumerate(names):
            fig["data"].append(trace("scatter", x=kmh, y=wear[:, i], mode="lines+markers", name=f"{n}, {case}",
                                     line=dict(color=COLOURS[i % len(COLOURS)], dash=dash), legendgroup=case,
                                     hovertemplate=f"{n}, {case}<br>%{{x:g}} km/h<br>W = %{{y:.5g}} N m<extra></extra>"))
    return [layout(fig, f"{core.study}: wear per axle, {core.maneuver.kind} (dashed: baseline)",
                    "speed [km/h]", "wear index W_i [N m]")]


def roll_load_transfer(res: dict, folder: Path | None = None) -> list[dict]:
    """Each axle's lateral load transfer [kN] against speed (the static roll model), and the roll angle."""
    core = core_result(res)
    names = _given(core.baseline.axles, "baseline.axles")
    kmh = [v * 3.6 for v in core.maneuver.speeds]
    # a route's equivalent stations, each of its own curvature, are no speed sweep: points, no line between them
    mode, at = ("markers", " of the route's equivalent station") if core.maneuver.curvature is not None else ("lines+markers", "")
    fig, angle = figure(), figure()
    for case, dash, ev in _cases(core):
        if "axle_load_transfer" not in ev.extra:  # the model's outputs: only the static roll model has these
            continue
        transfer = np.asarray(ev.extra["axle_load_transfer"], float) / 1e3  # n_speeds x n_axles
        for i, n in enumerate(names):
            fig["data"].append(trace("scatter", x=kmh, y=transfer[:, i], mode=mode, name=f"{n}, {case}",
                                     line=dict(color=COLOURS[i % len(COLOURS)], dash=dash), legendgroup=case,
                                     hovertemplate=f"{n}, {case}<br>%{{x:g}} km/h<br>dFz = %{{y:.4g}} kN<extra></extra>"))
        angle["data"].append(trace("scatter", x=kmh, y=np.degrees(ev.extra["roll_angle"]), mode=mode, name=case,
                                   line=dict(color="#444444", dash=dash),
                                   hovertemplate=f"{case}<br>%{{x:g}} km/h<br>phi = %{{y:.3f}} deg<extra></extra>"))
    srt = core.baseline.extra["rollover"]["srt"]
    return [layout(fig, f"{core.study}: load transfer per axle, inner to outer (dashed: baseline; SRT {srt:.3f} g)",
                   f"speed [km/h]{at}", "load transfer [kN]"),
            layout(angle, f"{core.study}: roll angle of the sprung mass", f"speed [km/h]{at}", "roll angle [deg]", height=360)]


def objective_scan(res: dict, folder: Path | None = None) -> list[dict]:
    core = core_result(res)
    s, opt = _given(core.scan, "scan"), _given(core.optimum, "optimum")
    var, unit = s.variable, s.unit
    ok = s.feasible or [True] * len(s.grid)
    fig = figure(trace("scatter", x=s.grid, y=[f if g else None for f, g in zip(s.objective, ok)], mode="lines",
                               name="objective scan", line=dict(color=COLOURS[0]),
                               hovertemplate=f"{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m<extra></extra>"))
    if not all(ok):  # outside the study's constraints: dashed, so the constrained optimum's place is explained
        fig["data"].append(trace("scatter", x=s.grid, y=[None if g else f for f, g in zip(s.objective, ok)], mode="lines",
                                 name="outside the study's constraints", line=dict(color="grey", dash="dash"),
                                 hovertemplate=f"{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m, "
                                               "breaks a constraint<extra></extra>"))
    marks = {"baseline": (opt.design_baseline[var], core.baseline.objective),
             "IPOPT optimum (within the constraints)": (opt.design[var], opt.objective)}
    for k, (name, (x, f)) in enumerate(marks.items()):
        fig["data"].append(trace("scatter", x=[x], y=[f], mode="markers", name=name,
                                 marker=dict(size=12, symbol=["circle-open", "star", "diamond", "square"][k % 4],
                                             color=COLOURS[(k + 1) % len(COLOURS)], line=dict(width=2)),
                                 hovertemplate=f"{name}<br>{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m<extra></extra>"))
    b = cast("BoundSection | None", _section(res, "bound")) if core.maneuver.kind != "route" else None  # a route's bound has no scan line
    if b is not None and b.status == "optimal":
        fig["data"].append(trace("scatter", x=[s.grid[0], s.grid[-1]], y=[b.bound, b.bound], mode="lines",
                                 name="convex lower bound (any steering)", line=dict(color="black", dash="dot"),
                                 hovertemplate="convex lower bound %{y:.6g} N m<extra></extra>"))
    return [layout(fig, f"{core.study}: {core.objective_spec.measure} objective against {var}",
                    f"{var} [{unit}]", "objective [N m]")]


DASHES = ("solid", "dash", "dot", "dashdot", "longdash")


CORE_FIGURES = {  # the core's figures; each stage names its own (optim.stages.registry)
    "wear_vs_speed.png": wear_vs_speed,
    "roll_load_transfer.png": roll_load_transfer,
    "objective_scan.png": objective_scan,
}
