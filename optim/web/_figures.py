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
    from optim.stages._pareto import FrontDesign, ParetoSection
    from optim.stages._sweep import ReducedSweep, RowSweep
    from optim.stages._transient import TransientSection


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


def pareto_front(res: dict, folder: Path | None = None) -> list[go.Figure]:
    """Wear against the signed handling change (the front minimises its size, so it may have a branch on
    each side of 0), as the PNG."""
    p = cast("ParetoSection", _section(res, "pareto"))
    names = [a["name"] for a in res["vehicle"]["axles"]]
    label = {"understeer_gradient_change": "understeer gradient", "yaw_rate_gain_change": "yaw-rate gain"}[p.handling]
    at = f" at {p.speed * 3.6:g} km/h" if p.speed else ""
    xlabel = f"change of {label}{at} from baseline [%]"
    hx = "handling change %{x:+.4g} %"
    # trials on the front (and repeats of a front design: samplers re-ask designs) are the front's points
    on_front = {(r.wear, r.handling_change_signed_percent) for r in p.front}
    feas = [t for t in p.trials if t.feasible and (t.wear, t.handling_change_signed_percent) not in on_front]
    fig = go.Figure(go.Scatter(x=[t.handling_change_signed_percent for t in feas], y=[t.wear for t in feas],
                               mode="markers", name="other feasible trials", marker=dict(size=5, color="#bbbbbb"),
                               text=[f"trial {t.number}<br>" + design_text(t.design) for t in feas],
                               hovertemplate="%{text}<br>wear %{y:.6g} N m<br>" + hx + "<extra></extra>"))
    front = sorted(p.front, key=lambda r: r.handling_change_signed_percent)

    def hover(r: FrontDesign) -> str:
        axles = "".join(f"<br>{n}: {w:.5g} N m" for n, w in zip(names, r.axle_wear))
        return f"Pareto design, trial {r.number}<br>" + design_text(r.design) + (
            "<br>wear per axle:" + axles if axles else "")

    fig.add_trace(go.Scatter(x=[r.handling_change_signed_percent for r in front], y=[r.wear for r in front],
                             mode="markers", name="Pareto front",
                             marker=dict(size=8, color=COLOURS[0]), line=dict(color=COLOURS[0]), text=[hover(r) for r in front],
                             hovertemplate="%{text}<br>objective %{y:.6g} N m<br>" + hx + "<extra></extra>"))
    marks = {"baseline": p.baseline}
    if p.optimum is not None:
        marks["single-objective optimum (IPOPT)"] = p.optimum
    for k, (name, m) in enumerate(marks.items()):
        fig.add_trace(go.Scatter(x=[m.handling_change_signed_percent], y=[m.wear], mode="markers", name=name,
                                 marker=dict(size=14, symbol=["star", "square"][k % 2], color=COLOURS[k + 1]),
                                 hovertemplate=f"{name}<br>wear %{{y:.6g}} N m<br>{hx}<extra></extra>"))
    bad = [t for t in p.trials if t.feasible is False]
    if bad:
        fig.add_trace(go.Scatter(x=[t.handling_change_signed_percent for t in bad], y=[t.wear for t in bad], mode="markers",
                                 name="infeasible trials (outside the constraints)",
                                 marker=dict(size=5, symbol="x", color=COLOURS[1], opacity=0.5),
                                 text=[f"trial {t.number} (infeasible)<br>" + design_text(t.design) for t in bad],
                                 hovertemplate="%{text}<br>wear %{y:.6g} N m<br>" + hx + "<extra></extra>"))
    return [layout(fig, f"{res['study']}: wear against handling (hover: design and wear per axle)", xlabel,
                   "wear objective [N m]")]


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


def transient(res: dict, folder: Path | None = None) -> list[go.Figure]:
    """Step response at each speed: yaw rate, side slip, wear rate (per axle) and cumulative wear (per axle)."""
    from plotly.subplots import make_subplots  # start-up time: plotly.subplots loads only when used (python -X importtime)

    data = cast("TransientSection", _section(res, "transient"))
    names = data.axles
    peak = max(max(r.peak_wear_power) / max(r.settled_wear_power) for r in data.runs)
    log_rate = peak > 5  # as the PNG: a large initial jump at low speed would flatten the rest
    fig = make_subplots(rows=2, cols=2, horizontal_spacing=0.1, vertical_spacing=0.14,
                        subplot_titles=["yaw rate", "vehicle side slip", "wear rate per axle", "cumulative wear per axle"])
    for k, run in enumerate(data.runs):
        r, lab, dash = run.response, f"{run.speed * 3.6:g} km/h", DASHES[k % len(DASHES)]
        t = r["time"]
        for col, key in ((1, "yaw_rate"), (2, "beta")):
            fig.add_trace(go.Scatter(x=t, y=np.degrees(r[key]), mode="lines", name=lab, legendgroup=lab,
                                     showlegend=col == 1, line=dict(color=COLOURS[k % len(COLOURS)], dash=dash),
                                     hovertemplate=f"{lab}<br>t = %{{x:.3g}} s<br>%{{y:.4g}} deg{'/s' if col == 1 else ''}"
                                                   "<extra></extra>"), row=1, col=col)
        power, cum = np.asarray(r["wear_power"], float), np.asarray(r["cumulative_wear"], float)
        top = max(run.settled_wear_power)
        for i, n in enumerate(names):
            style = dict(color=COLOURS[(i + 3) % len(COLOURS)], dash=dash)
            fig.add_trace(go.Scatter(x=t, y=power[:, i] / top, mode="lines", name=f"{n}, {lab}", legendgroup=f"{n}{lab}",
                                     line=style, hovertemplate=f"{n}, {lab}<br>t = %{{x:.3g}} s<br>%{{y:.4g}}<extra></extra>"),
                          row=2, col=1)
            fig.add_trace(go.Scatter(x=t, y=cum[:, i], mode="lines", name=f"{n}, {lab}", legendgroup=f"{n}{lab}",
                                     showlegend=False, line=style,
                                     hovertemplate=f"{n}, {lab}<br>t = %{{x:.3g}} s<br>%{{y:.5g}} N m<extra></extra>"),
                          row=2, col=2)
    layout(fig, f"{res['study']}: response to a {math.degrees(data.steer):g} deg step steer",
            "time after the step [s]", "yaw rate [deg/s]", height=760)
    fig.update_annotations(font_size=12)
    for row, col in ((1, 2), (2, 1), (2, 2)):
        fig.update_xaxes(title_text="time after the step [s]", row=row, col=col)
    fig.update_yaxes(title_text="side slip beta [deg]", row=1, col=2)
    rate_range = [-3, math.log10(1.5 * peak)] if log_rate else None  # from 1e-3, as the PNG: the start is 0
    fig.update_yaxes(title_text="wear rate / largest settled rate [-]", type="log" if log_rate else "linear",
                     range=rate_range, dtick=1 if log_rate else None, row=2, col=1)
    top_cum = max(float(np.max(r.response["cumulative_wear"])) for r in data.runs)
    fig.update_yaxes(title_text="cumulative wear [N m]", type="log", row=2, col=2,
                     range=[math.log10(top_cum) - 5, math.log10(top_cum) + 0.2], dtick=1)  # five decades: the start is 0
    return [fig]


CORE_FIGURES = {  # the core's figures; each stage names its own (optim.stages.registry)
    "wear_vs_speed.png": wear_vs_speed,
    "roll_load_transfer.png": roll_load_transfer,
    "objective_scan.png": objective_scan,
}
