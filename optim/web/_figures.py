"""Interactive plotly figures of a run, from results.json (and the sweep's Parquet chunks).

A builder ``(results, folder) -> [Figure]`` draws a report PNG's interactive twin: ``CORE_FIGURES``
for the core's, and each stage names its own (``optim.stages.registry``, ``STAGES.web_figures()``).
The web report shows those figures where report.md shows the PNG. A PNG without a builder is
embedded as it is.
Every axis has its unit; hover texts give the design of a point.
"""
from __future__ import annotations

import itertools
import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np
import plotly.graph_objects as go

from optim._colours import COLOURS  # the same colour for an axle as in report.md's PNGs
from optim.results import Section
from optim.stages import section_type
from optim.sweep._plots import BINS, edges, pair_minimum

if TYPE_CHECKING:
    import pyarrow as pa

    from optim.stages._bound import BoundSection
    from optim.stages._search import Candidate, DenseGrid, SearchSection, Trial
    from optim.stages._sweep import ReducedSweep, RowSweep


FONT = dict(family="sans-serif", size=13)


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


def wear_vs_speed(res: dict, folder: Path | None = None) -> list[go.Figure]:
    names = [a["name"] for a in res["vehicle"]["axles"]]
    kmh = [v * 3.6 for v in res["maneuver"]["speeds"]]
    fig = go.Figure()
    for case, dash in (("baseline", "dash"), ("optimum", "solid")):
        if case not in res:
            continue
        wear = np.asarray(res[case]["wear"], float)  # n_speeds x n_axles
        for i, n in enumerate(names):
            fig.add_trace(go.Scatter(x=kmh, y=wear[:, i], mode="lines+markers", name=f"{n}, {case}",
                                     line=dict(color=COLOURS[i % len(COLOURS)], dash=dash), legendgroup=case,
                                     hovertemplate=f"{n}, {case}<br>%{{x:g}} km/h<br>W = %{{y:.5g}} N m<extra></extra>"))
    return [layout(fig, f"{res['study']}: wear per axle, {res['maneuver']['kind']} (dashed: baseline)",
                    "speed [km/h]", "wear index W_i [N m]")]


def roll_load_transfer(res: dict, folder: Path | None = None) -> list[go.Figure]:
    """Each axle's lateral load transfer [kN] against speed (the static roll model), and the roll angle."""
    names = [a["name"] for a in res["vehicle"]["axles"]]
    kmh = [v * 3.6 for v in res["maneuver"]["speeds"]]
    fig, angle = go.Figure(), go.Figure()
    for case, dash in (("baseline", "dash"), ("optimum", "solid")):
        ex = res.get(case, {}).get("evaluation", res.get(case)) if case == "optimum" else res.get(case)
        if not ex or "axle_load_transfer" not in ex:
            continue
        transfer = np.asarray(ex["axle_load_transfer"], float) / 1e3  # n_speeds x n_axles
        for i, n in enumerate(names):
            fig.add_trace(go.Scatter(x=kmh, y=transfer[:, i], mode="lines+markers", name=f"{n}, {case}",
                                     line=dict(color=COLOURS[i % len(COLOURS)], dash=dash), legendgroup=case,
                                     hovertemplate=f"{n}, {case}<br>%{{x:g}} km/h<br>dFz = %{{y:.4g}} kN<extra></extra>"))
        angle.add_trace(go.Scatter(x=kmh, y=np.degrees(ex["roll_angle"]), mode="lines+markers", name=case,
                                   line=dict(color="#444444", dash=dash),
                                   hovertemplate=f"{case}<br>%{{x:g}} km/h<br>phi = %{{y:.3f}} deg<extra></extra>"))
    srt = res["baseline"]["rollover"]["srt"]
    return [layout(fig, f"{res['study']}: load transfer per axle, inner to outer (dashed: baseline; SRT {srt:.3f} g)",
                   "speed [km/h]", "load transfer [kN]"),
            layout(angle, f"{res['study']}: roll angle of the sprung mass", "speed [km/h]", "roll angle [deg]", height=360)]


def objective_scan(res: dict, folder: Path | None = None) -> list[go.Figure]:
    s, opt = res["scan"], res["optimum"]
    var, unit = s["variable"], s["unit"]
    ok = s.get("feasible") or [True] * len(s["grid"])
    fig = go.Figure(go.Scatter(x=s["grid"], y=[f if g else None for f, g in zip(s["objective"], ok)], mode="lines",
                               name="objective scan", line=dict(color=COLOURS[0]),
                               hovertemplate=f"{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m<extra></extra>"))
    if not all(ok):  # outside the study's constraints: dashed, so the constrained optimum's place is explained
        fig.add_trace(go.Scatter(x=s["grid"], y=[None if g else f for f, g in zip(s["objective"], ok)], mode="lines",
                                 name="outside the study's constraints", line=dict(color="grey", dash="dash"),
                                 hovertemplate=f"{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m, "
                                               "breaks a constraint<extra></extra>"))
    marks = {"baseline": (opt["design_baseline"][var], res["baseline"]["objective"]),
             "IPOPT optimum (within the constraints)": (opt["design"][var], opt["objective"])}
    marks.update({k: tuple(v) for k, v in (res.get("scan_marks") or {}).items()})
    for k, (name, (x, f)) in enumerate(marks.items()):
        fig.add_trace(go.Scatter(x=[x], y=[f], mode="markers", name=name,
                                 marker=dict(size=12, symbol=["circle-open", "star", "diamond", "square"][k % 4],
                                             color=COLOURS[(k + 1) % len(COLOURS)], line=dict(width=2)),
                                 hovertemplate=f"{name}<br>{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m<extra></extra>"))
    b = cast("BoundSection | None", _section(res, "bound")) if res["maneuver"]["kind"] != "route" else None  # a route's bound has no scan line
    if b is not None and b.status == "optimal":
        fig.add_trace(go.Scatter(x=[s["grid"][0], s["grid"][-1]], y=[b.bound, b.bound], mode="lines",
                                 name="convex lower bound (any steering)", line=dict(color="black", dash="dot"),
                                 hovertemplate="convex lower bound %{y:.6g} N m<extra></extra>"))
    return [layout(fig, f"{res['study']}: {res['objective_spec']['measure']} objective against {var}",
                    f"{var} [{unit}]", "objective [N m]")]


def search_history(res: dict, folder: Path | None = None) -> list[go.Figure]:
    srch = cast("SearchSection", _section(res, "search"))
    trials = srch.trials
    best_f = srch.best.objective
    fig = go.Figure()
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
        fig.add_trace(go.Scatter(x=[t.number for t in ts], y=y, mode="markers", name=f"trial: {name}",
                                 marker=dict(size=6, color=[COLOURS[0], "#999999", COLOURS[1]][k],
                                             symbol=["circle", "x", "triangle-down"][k]),
                                 text=text, hovertemplate="%{text}<br>objective %{y:.6g} N m<extra></extra>"))
    n = [t.number for t in trials]
    vals = [t.value if t.feasible and answered(t) else math.inf for t in trials]
    order = np.argsort(n, kind="stable")
    best = np.minimum.accumulate(np.asarray(vals, float)[order])
    shown = np.isfinite(best)
    fig.add_trace(go.Scatter(x=np.asarray(n)[order][shown], y=best[shown], mode="lines", line_shape="hv",
                             name="best so far", line=dict(color=COLOURS[1], width=2), hoverinfo="skip"))
    fig.add_trace(go.Scatter(x=[min(n, default=0), max(n, default=1)], y=[best_f, best_f], mode="lines",
                             name=f"reported optimum {best_f:.6g}", line=dict(color="black", dash="dash"), hoverinfo="skip"))
    if finite:  # the valley, not the worst trials' spread
        hi = float(np.percentile(finite, 90))
        fig.update_yaxes(range=[best_f - 0.05 * (hi - best_f + 1e-12 * abs(best_f)), hi + 0.05 * (hi - best_f)])
    figs = [layout(fig, f"{res['study']}: optuna trials (hover: the trial's design)", "trial number", "objective [N m]")]
    grid = srch.grid
    if grid is not None and len(grid.variables) == 1:
        figs.append(_search_grid(res, grid, srch.candidates))
    return figs


def _search_grid(res: dict, grid: DenseGrid, candidates: list[Candidate]) -> go.Figure:
    var, unit = grid.variables[0], grid.units[0]
    x = np.asarray(grid.axes[0], float)
    g = np.asarray(grid.objective, float)
    feas = np.asarray(grid.feasible, bool)
    fig = go.Figure(go.Scatter(x=x, y=np.where(feas, g, np.nan), mode="lines", name=f"dense grid, {x.size} points",
                               line=dict(color=COLOURS[0]),
                               hovertemplate=f"{var} = %{{x:.6g}} [{unit}]<br>objective %{{y:.6g}} N m<extra></extra>"))
    if not feas.all():
        fig.add_trace(go.Scatter(x=x, y=np.where(~feas, g, np.nan), mode="lines", name="grid (breaks a constraint)",
                                 line=dict(color="#999999", dash="dot"), hoverinfo="skip"))
    for k, c in enumerate(candidates):
        fig.add_trace(go.Scatter(x=[c.design[var]], y=[c.objective], mode="markers", name=c.source,
                                 marker=dict(size=11 - k, symbol="diamond-open", color=COLOURS[(k + 1) % len(COLOURS)],
                                             line=dict(width=2)),
                                 hovertemplate=f"{c.source}<br>{var} = %{{x:.8g}}<br>objective %{{y:.8g}} N m<extra></extra>"))
    return layout(fig, f"{res['study']}: dense grid and the candidates (zoom in on the valley)", f"{var} [{unit}]",
                   "objective [N m]")


def bound_relation(res: dict, folder: Path | None = None) -> list[go.Figure]:
    b = cast("BoundSection", _section(res, "bound"))
    kmh = [v * 3.6 for v in res["maneuver"]["speeds"]]
    fig = go.Figure()
    for k, (axle, ratio) in enumerate(b.solution.steer_ratio.items()):
        fig.add_trace(go.Scatter(x=kmh, y=ratio, mode="lines+markers", name=f"{axle}: ideal ratio (convex bound)",
                                 line=dict(color=COLOURS[k % len(COLOURS)]),
                                 hovertemplate=f"{axle}<br>%{{x:g}} km/h<br>ratio %{{y:.5g}}<extra></extra>"))
        for case, dash in (("relation_baseline", "dash"), ("relation_optimum", "dot")):
            relation = getattr(b, case) or {}
            if axle in relation:
                fig.add_trace(go.Scatter(x=[kmh[0], kmh[-1]], y=[relation[axle]] * 2, mode="lines",
                                         name=f"{axle}: {case.split('_')[1]} fixed relation",
                                         line=dict(color=COLOURS[k % len(COLOURS)], dash=dash),
                                         hovertemplate=f"{case.split('_')[1]} %{{y:.5g}}<extra></extra>"))
    return [layout(fig, f"{res['study']}: ideal steering relation against speed", "speed [km/h]",
                    "steer angle ratio to the first axle [-]")]


# --- sweep heat maps: the chunks, binned as the PNG is, with a control for the pair and the quantity ---

def sweep_data(res: dict, folder: Path) -> dict | None:
    """Heat-map grids of the sweep: for each pair of design variables and each quantity (the objective,
    the worst axle's wear at each speed), the minimum over the other variables in each bin of the
    feasible designs. Reads the Parquet chunks one at a time (memory bounded by the chunk size)."""
    import pyarrow.dataset as ds  # start-up time: pyarrow.dataset loads only when used (python -X importtime)

    sw = cast("RowSweep | ReducedSweep", _section(res, "sweep"))
    chunks = folder / "sweep" / "chunks"
    if not chunks.is_dir():
        return None
    labels = list(res["optimum"]["design"])
    dataset = ds.dataset(str(chunks), format="parquet")
    meta = json.loads((dataset.schema.metadata or {}).get(b"units", b"{}"))
    units = {lab: meta.get(lab, "-") for lab in labels}
    axles = [a["name"] for a in res["vehicle"]["axles"]]
    where = ds.field(sw.value_column) == sw.values[0] if sw.value_column else None  # several radii: the first
    speeds = sw.speeds

    def tables(columns: list[str]) -> Iterator[pa.Table]:
        for fragment in dataset.get_fragments():
            yield fragment.to_table(columns=columns, filter=where)

    # pass 1: infeasible designs, each variable's range and levels (a grid's levels are its bins)
    n = int(sw.n_designs)
    bad = np.zeros(n, bool)
    lo = {lab: np.inf for lab in labels}
    hi = {lab: -np.inf for lab in labels}
    levels: dict[str, set[float]] = {lab: set() for lab in labels}
    for t in tables(["design_index", "feasible", "speed", *labels]):
        idx = t["design_index"].to_numpy()
        bad[idx[~t["feasible"].to_numpy()]] = True
        for lab in labels:
            x = t[lab].to_numpy()
            if x.size:
                lo[lab], hi[lab] = min(lo[lab], float(x.min())), max(hi[lab], float(x.max()))
                if len(levels[lab]) <= BINS:
                    levels[lab].update(np.unique(x)[: BINS + 1].tolist())
    if not np.isfinite(list(lo.values())).all():
        return None
    ed = {lab: edges(np.array(sorted(levels[lab])), lo[lab], hi[lab]) if len(levels[lab]) <= BINS
          else np.linspace(lo[lab], hi[lab], BINS + 1) for lab in labels}
    # pass 2: bin minima, chunk by chunk
    quantities = ["objective (all speeds)"] + [f"worst axle's wear at {v * 3.6:g} km/h" for v in speeds]
    pairs = list(itertools.combinations(labels, 2))
    grids: dict[str, np.ndarray] = {}
    for t in tables(["design_index", "speed", "objective", *labels, *(f"wear_{a}" for a in axles)]):
        ok = ~bad[t["design_index"].to_numpy()]
        speed = t["speed"].to_numpy()
        wear = np.max(np.column_stack([t[f"wear_{a}"].to_numpy() for a in axles]), axis=1)
        for q, rows, f in [(quantities[0], speed == speeds[0], t["objective"].to_numpy())] + [
                (qk, speed == v, wear) for qk, v in zip(quantities[1:], speeds)]:
            sel = ok & rows & np.isfinite(f)
            if not sel.any():
                continue
            for a, b in pairs:
                z = pair_minimum(t[a].to_numpy()[sel], t[b].to_numpy()[sel], f[sel], ed[a], ed[b])
                key = f"{a} / {b}|{q}"
                grids[key] = z if key not in grids else np.fmin(grids[key], z)
    maps = {}
    for key, z in grids.items():
        a, b = key.split("|")[0].split(" / ")
        finite = z[np.isfinite(z)]
        maps[key] = {"x": ((ed[a][:-1] + ed[a][1:]) / 2).tolist(), "y": ((ed[b][:-1] + ed[b][1:]) / 2).tolist(),
                     "zmin": float(finite.min()), "zmax": float(np.percentile(finite, 95)),  # outliers saturate
                     "z": [[None if not np.isfinite(v) else float(v) for v in row] for row in z],
                     "xlabel": f"{a} [{units[a]}]", "ylabel": f"{b} [{units[b]}]", "pair": [a, b]}
    marks = {"IPOPT optimum": res["optimum"]["design"], "baseline": res["optimum"]["design_baseline"]}
    if sw.best:
        marks["best sampled"] = sw.best[0].design
    return {"pairs": [f"{a} / {b}" for a, b in pairs], "quantities": quantities,
            "maps": maps, "marks": marks, "feasible": int((~bad).sum()), "designs": n}


def sweep_heat_maps(res: dict, folder: Path | str | None) -> tuple[list[go.Figure], dict] | None:
    data = sweep_data(res, Path(folder)) if folder else None
    if not data or not data["maps"]:
        return None
    key = f"{data['pairs'][0]}|{data['quantities'][0]}"
    m = data["maps"][key]
    fig = go.Figure(go.Heatmap(x=m["x"], y=m["y"], z=m["z"], zmin=m["zmin"], zmax=m["zmax"], colorscale="Viridis",
                               colorbar=dict(title="min [N m]"),
                               hovertemplate="%{x:.4g}, %{y:.4g}<br>min %{z:.6g} N m<extra></extra>"))
    for k, (name, d) in enumerate(data["marks"].items()):
        a, b = m["pair"]
        fig.add_trace(go.Scatter(x=[d[a]], y=[d[b]], mode="markers", name=name,
                                 marker=dict(size=13, symbol=["circle-open", "square-open", "star"][k % 3],
                                             color=["cyan", "orange", "red"][k % 3], line=dict(width=2))))
    fig = layout(fig, f"{res['study']}: minimum over the other variables ({data['feasible']} feasible of "
                       f"{data['designs']} designs)", m["xlabel"], m["ylabel"], height=520)
    fig.update_layout(legend=dict(orientation="h", y=-0.18))
    return [fig], data


DASHES = ("solid", "dash", "dot", "dashdot", "longdash")


CORE_FIGURES = {  # the core's figures; each stage names its own (optim.stages.registry)
    "wear_vs_speed.png": wear_vs_speed,
    "roll_load_transfer.png": roll_load_transfer,
    "objective_scan.png": objective_scan,
}
