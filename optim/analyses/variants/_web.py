"""The variants' interactive figures in report.html (plotly), from results.json: each variant's per-axle wear
change under both comparisons, the case grids per maneuver kind and the verdict's sensitivity."""
from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np

from optim.analyses.variants._report import _share_of_reference
from optim.reporting._colours import COLOURS  # the same colour for an axle as in report.md's PNGs
from optim.web._figures import DASHES, axis, cell, design_text, layout, subplots, trace, update

KIND_TEXT = {"step_steer": "the paper's comparison: the same steering input",
             "fixed_path": "the fair comparison: the same circle at each speed"}


def _srt_text(r: dict | None) -> str:
    """A variant's static rollover threshold for its hover text (nothing on a rigid body)."""
    if not r:
        return ""
    return (f"<br>SRT {r['srt']:.3f} g at roll angle {math.degrees(r['roll_angle_at_srt']):.1f} deg"
            + ("" if r["roll_angle_within_range"] else " (past the small-angle range: an estimate)"))


def _note_size(fig: dict, size: int) -> None:
    """The font size of every annotation (the plots' titles)."""
    for note in fig["layout"].get("annotations", []):
        note["font"]["size"] = size


def variants_change(res: dict, folder: Path | None = None) -> list[dict]:
    """Each variant's per-axle wear change against the reference, under each comparison (one panel each)."""
    v = res["variants"]
    kinds, axles, ref = v["kinds"], v["axles"], v["reference"]
    cases = [(n, c) for n, c in v["cases"].items() if n != ref]
    fig = subplots(1, len(kinds), [f"{k}: {KIND_TEXT.get(k, k)}" for k in kinds], horizontal_spacing=0.04, shared_yaxes=True)
    for col, kind in enumerate(kinds, 1):
        for i, axle in enumerate(axles):
            x, y, text = [], [], []
            for name, c in cases:
                r = c["kinds"][kind]
                design = r.get("design") or {}
                x.append(name)
                y.append(r["axle_wear_change_percent"][i])
                text.append(f"{name} ({c.get('description', '')})<br>{axle}: {r['axle_wear'][i]:.5g} N m "
                            f"(original {r['reference_axle_wear'][i]:.5g})<br>total change {r['total_change_percent']:+.2f} %"
                            f"<br>lateral acceleration change {r['lateral_acceleration_change_percent']:+.2f} %"
                            + _srt_text(r.get("rollover"))
                            + ("<br>optimised: " + design_text(design) if design else ""))
            fig["data"].append(trace("bar", x=x, y=y, name=axle, legendgroup=axle, showlegend=col == 1,
                                     marker=dict(color=COLOURS[i % len(COLOURS)]), text=text, textposition="none",
                                     hovertemplate="%{text}<br>change %{y:+.2f} %<extra>" + kind + "</extra>",
                                     **cell(len(kinds), 1, col)))
    layout(fig, f"{res['study']}: per-axle wear change (sum over speeds; hover: the variant)", "variant",
            f"wear change against {ref} [%]", barmode="group", height=480)
    for col in range(2, len(kinds) + 1):
        update(axis(fig, "x", 1, col, len(kinds)), dict(title=dict(text="variant")))
    _note_size(fig, 12)
    update(fig["layout"], dict(margin=dict(t=95)))
    return [fig]


def variants_cases(res: dict, folder: Path | None = None, kind: str = "step_steer", absolute: bool = False) -> list[dict]:
    """Wear per axle against speed, one panel per variant, the reference dotted in the others;
    normalised as the paper does (the largest over all variants of this comparison = 1) or absolute."""
    v = res["variants"]
    names, ref = v["axles"], v["reference"]
    cases = list(v["cases"].items())
    kmh = [x * 3.6 for x in v["speeds"]]
    ncols = min(3, len(cases))
    nrows = math.ceil(len(cases) / ncols)
    titles = []
    for name, c in cases:
        t = name if c.get("description") in ("-", name, None) else f"{name}: {c['description']}"
        design = c["kinds"][kind].get("design")
        titles.append(t + ("<br>(" + ", ".join(f"{k} = {x:.3f}" for k, x in design.items()) + ")" if design else ""))
    fig = subplots(nrows, ncols, titles, horizontal_spacing=0.05, vertical_spacing=0.16 if nrows > 1 else 0.1,
                   shared_xaxes=True, shared_yaxes=True)
    scale = 1.0 if absolute else max(float(np.max(c["kinds"][kind]["wear"])) for _, c in cases)
    unit = "N m per m" if absolute else "-"
    ref_wear = np.asarray(v["cases"][ref]["kinds"][kind]["wear"], float) / scale
    for j, (name, c) in enumerate(cases):
        row, col = j // ncols + 1, j % ncols + 1
        wear = np.asarray(c["kinds"][kind]["wear"], float) / scale
        for i, axle in enumerate(names):
            colour = COLOURS[i % len(COLOURS)]
            if name != ref:
                fig["data"].append(trace("scatter", x=kmh, y=ref_wear[:, i], mode="lines", name=f"{axle} ({ref})",
                                         legendgroup=f"{axle}-ref", showlegend=j == 1, line=dict(color=colour, dash="dot"),
                                         hovertemplate=f"{axle}, {ref}<br>%{{x:g}} km/h<br>%{{y:.4g}} [{unit}]<extra></extra>",
                                         **cell(ncols, row, col)))
            fig["data"].append(trace("scatter", x=kmh, y=wear[:, i], mode="lines+markers", name=axle, legendgroup=axle,
                                     showlegend=j == 0, line=dict(color=colour), marker=dict(size=5),
                                     hovertemplate=f"{axle}, {name}<br>%{{x:g}} km/h<br>%{{y:.4g}} [{unit}]<extra></extra>",
                                     **cell(ncols, row, col)))
    what = "absolute" if absolute else "normalised as the paper does"
    layout(fig, f"{res['study']}: wear per axle ({what}), {kind} - {KIND_TEXT.get(kind, kind)}", "speed [km/h]",
           "wear index [N m per m]" if absolute else "proportional to wear (largest = 1) [-]",
           height=170 + 300 * nrows)
    _note_size(fig, 11)
    update(fig["layout"], dict(margin=dict(t=110)))
    for key, ax in fig["layout"].items():
        if key.startswith("yaxis"):
            ax["matches"] = "y"  # one scale for every panel, as the PNG
    for j in range(len(cases)):
        update(axis(fig, "x", j // ncols + 1, j % ncols + 1, ncols), dict(title=dict(text="speed [km/h]"), showticklabels=True))
        if j % ncols == 0:
            update(axis(fig, "y", j // ncols + 1, 1, ncols),
                   dict(title=dict(text="wear index [N m per m]" if absolute else "largest = 1 [-]")))
    return [fig]


def variants_sensitivity(res: dict, folder: Path | None = None) -> list[dict]:
    """Per-axle wear (share, or the focus case's change) over the swept preset number, one panel per
    comparison; hover: the verdict at that value."""
    v = res["variants"]
    sens, names, kinds = v["sensitivity"], v["axles"], v["kinds"]
    xs = [row[sens["key"]] for row in sens["rows"]]
    original = sens["focus"] == "original"
    ylabel = "share of the total wear [%]" if original else f"wear change of '{sens['focus']}'<br>[% of the reference's total wear]"
    fig = subplots(1, len(kinds), list(kinds), horizontal_spacing=0.1)
    for col, kind in enumerate(kinds, 1):
        verdicts = [f"claim {'holds' if row['holds'][kind] else 'does not hold'} here ({kind}); verdict {row['verdict']}"
                    for row in sens["rows"]]
        bottom = np.inf
        for i, axle in enumerate(names):
            ys = [100 * row["focus_axle_wear"][kind][i] / sum(row["focus_axle_wear"][kind]) if original
                  else _share_of_reference(row, kind, i) for row in sens["rows"]]
            bottom = min(bottom, *ys)
            fig["data"].append(trace("scatter", x=xs, y=ys, mode="lines+markers", name=axle, legendgroup=axle, showlegend=col == 1,
                                     line=dict(color=COLOURS[i % len(COLOURS)], dash=DASHES[i % len(DASHES)]),
                                     text=verdicts, hovertemplate=f"{axle}<br>%{{x:.4g}}: %{{y:.3g}} %<br>%{{text}}"
                                                                  "<extra></extra>", **cell(len(kinds), 1, col)))
        held = [x for x, row in zip(xs, sens["rows"]) if row["holds"][kind]]
        if held:  # as the PNG: triangles along the bottom where the claim holds
            fig["data"].append(trace("scatter", x=held, y=[bottom] * len(held), mode="markers", name="claim holds here",
                                     legendgroup="holds", showlegend=not any(t.get("name") == "claim holds here" for t in fig["data"]),
                                     marker=dict(symbol="triangle-up", size=11, color="black"),
                                     hovertemplate="claim holds at %{x:.4g}<extra>" + kind + "</extra>",
                                     **cell(len(kinds), 1, col)))
        update(axis(fig, "x", 1, col, len(kinds)), dict(title=dict(text=sens["label"])))
        update(axis(fig, "y", 1, col, len(kinds)), dict(title=dict(text=ylabel)))
    layout(fig, f"{res['study']}: sensitivity of the verdict to {sens['label']} (hover: the verdict there)",
           sens["label"], ylabel)
    _note_size(fig, 12)
    update(fig["layout"], dict(margin=dict(t=90)))
    return [fig]


def variants_figure(kind: str, absolute: bool) -> functools.partial:
    """The builder of the variants stage's case grid under maneuver ``kind`` (``absolute``: wear, not change)."""
    return functools.partial(variants_cases, kind=kind, absolute=absolute)
