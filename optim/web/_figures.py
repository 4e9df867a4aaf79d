"""Interactive plotly figures of a run, from results.json.

A builder ``(results, folder) -> [Figure]`` draws a report PNG's interactive twin: ``CORE_FIGURES``
for the core's, and each stage names its own (``optim.stages.registry``, ``STAGES.web_figures()``).
Each reads its sections typed, as report.md does: the core's as ``SolveResult.from_dict``
(``core_result``), a stage's as its own ``Section`` class.
The web report shows those figures where report.md shows the PNG. A PNG without a builder is
embedded as it is.
Every axis has its unit; hover texts give the design of a point.
"""
from __future__ import annotations

from dataclasses import fields
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar, cast

import numpy as np
import plotly.graph_objects as go

from optim.reporting._colours import COLOURS  # the same colour for an axle as in report.md's PNGs
from optim.results import Evaluation, Section, SolveResult
from optim.stages import section_type
from optim.study import Maneuver  # noqa: F401 - SolveResult's maneuver, which from_dict resolves from optim.study

if TYPE_CHECKING:
    from optim.analyses.bound._sections import BoundSection


FONT = dict(family="sans-serif", size=13)
T = TypeVar("T")
_CORE_KEYS = frozenset(f.name for f in fields(SolveResult))


def layout(fig: go.Figure, title: str, x: str, y: str, **kw: object) -> go.Figure:
    # plotly's "none" template and a few axis settings: a full template (plotly_white) costs a deep copy per figure
    axis = dict(showgrid=True, gridcolor="#e6e6e6", zeroline=True, zerolinecolor="#c8c8c8", linecolor="#999999",
                ticks="outside", tickcolor="#999999", automargin=True)
    fig.update_layout(title=dict(text=title, font=dict(size=15)), xaxis=dict(title=x, **axis),
                      yaxis=dict(title=y, **axis), font=FONT, template="none", paper_bgcolor="white",
                      plot_bgcolor="white", margin=dict(l=70, r=30, t=60, b=60), height=kw.pop("height", 460),
                      legend=dict(font=dict(size=11)), hovermode="closest", **kw)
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


def wear_vs_speed(res: dict, folder: Path | None = None) -> list[go.Figure]:
    core = core_result(res)
    names = _given(core.baseline.axles, "baseline.axles")
    kmh = [v * 3.6 for v in core.maneuver.speeds]
    fig = go.Figure()
    for case, dash, ev in _cases(core):
        wear = np.asarray(ev.wear, float)  # n_speeds x n_axles
        for i, n in enumerate(names):
            fig.add_trace(go.Scatter(x=kmh, y=wear[:, i], mode="lines+markers", name=f"{n}, {case}",
                                     line=dict(color=COLOURS[i % len(COLOURS)], dash=dash), legendgroup=case,
                                     hovertemplate=f"{n}, {case}<br>%{{x:g}} km/h<br>W = %{{y:.5g}} N m<extra></extra>"))
    return [layout(fig, f"{core.study}: wear per axle, {core.maneuver.kind} (dashed: baseline)",
                    "speed [km/h]", "wear index W_i [N m]")]


def roll_load_transfer(res: dict, folder: Path | None = None) -> list[go.Figure]:
    """Each axle's lateral load transfer [kN] against speed (the static roll model), and the roll angle."""
    core = core_result(res)
    names = _given(core.baseline.axles, "baseline.axles")
    kmh = [v * 3.6 for v in core.maneuver.speeds]
    fig, angle = go.Figure(), go.Figure()
    for case, dash, ev in _cases(core):
        if "axle_load_transfer" not in ev.extra:  # the model's outputs: only the static roll model has these
            continue
        transfer = np.asarray(ev.extra["axle_load_transfer"], float) / 1e3  # n_speeds x n_axles
        for i, n in enumerate(names):
            fig.add_trace(go.Scatter(x=kmh, y=transfer[:, i], mode="lines+markers", name=f"{n}, {case}",
                                     line=dict(color=COLOURS[i % len(COLOURS)], dash=dash), legendgroup=case,
                                     hovertemplate=f"{n}, {case}<br>%{{x:g}} km/h<br>dFz = %{{y:.4g}} kN<extra></extra>"))
        angle.add_trace(go.Scatter(x=kmh, y=np.degrees(ev.extra["roll_angle"]), mode="lines+markers", name=case,
                                   line=dict(color="#444444", dash=dash),
                                   hovertemplate=f"{case}<br>%{{x:g}} km/h<br>phi = %{{y:.3f}} deg<extra></extra>"))
    srt = core.baseline.extra["rollover"]["srt"]
    return [layout(fig, f"{core.study}: load transfer per axle, inner to outer (dashed: baseline; SRT {srt:.3f} g)",
                   "speed [km/h]", "load transfer [kN]"),
            layout(angle, f"{core.study}: roll angle of the sprung mass", "speed [km/h]", "roll angle [deg]", height=360)]


def objective_scan(res: dict, folder: Path | None = None) -> list[go.Figure]:
    core = core_result(res)
    s, opt = _given(core.scan, "scan"), _given(core.optimum, "optimum")
    var, unit = s.variable, s.unit
    ok = s.feasible or [True] * len(s.grid)
    fig = go.Figure(go.Scatter(x=s.grid, y=[f if g else None for f, g in zip(s.objective, ok)], mode="lines",
                               name="objective scan", line=dict(color=COLOURS[0]),
                               hovertemplate=f"{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m<extra></extra>"))
    if not all(ok):  # outside the study's constraints: dashed, so the constrained optimum's place is explained
        fig.add_trace(go.Scatter(x=s.grid, y=[None if g else f for f, g in zip(s.objective, ok)], mode="lines",
                                 name="outside the study's constraints", line=dict(color="grey", dash="dash"),
                                 hovertemplate=f"{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m, "
                                               "breaks a constraint<extra></extra>"))
    marks = {"baseline": (opt.design_baseline[var], core.baseline.objective),
             "IPOPT optimum (within the constraints)": (opt.design[var], opt.objective)}
    for k, (name, (x, f)) in enumerate(marks.items()):
        fig.add_trace(go.Scatter(x=[x], y=[f], mode="markers", name=name,
                                 marker=dict(size=12, symbol=["circle-open", "star", "diamond", "square"][k % 4],
                                             color=COLOURS[(k + 1) % len(COLOURS)], line=dict(width=2)),
                                 hovertemplate=f"{name}<br>{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m<extra></extra>"))
    b = cast("BoundSection | None", _section(res, "bound")) if core.maneuver.kind != "route" else None  # a route's bound has no scan line
    if b is not None and b.status == "optimal":
        fig.add_trace(go.Scatter(x=[s.grid[0], s.grid[-1]], y=[b.bound, b.bound], mode="lines",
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
