"""The bound's interactive figure in report.html (plotly), from results.json: the ideal steering relation
against speed beside the fixed ones."""
from __future__ import annotations

from pathlib import Path

from optim.analyses.bound._sections import BoundSection
from optim.reporting._colours import COLOURS  # the same colour for an axle as in report.md's PNGs
from optim.web._figures import figure, layout, trace


def bound_relation(res: dict, folder: Path | None = None) -> list[dict]:
    b = BoundSection.from_dict(res["bound"])
    kmh = [v * 3.6 for v in res["maneuver"]["speeds"]]
    fig = figure()
    for k, (axle, ratio) in enumerate(b.solution.steer_ratio.items()):
        fig["data"].append(trace("scatter", x=kmh, y=ratio, mode="lines+markers", name=f"{axle}: ideal ratio (convex bound)",
                                 line=dict(color=COLOURS[k % len(COLOURS)]),
                                 hovertemplate=f"{axle}<br>%{{x:g}} km/h<br>ratio %{{y:.5g}}<extra></extra>"))
        for case, dash in (("relation_baseline", "dash"), ("relation_optimum", "dot")):
            relation = getattr(b, case) or {}
            if axle in relation:
                fig["data"].append(trace("scatter", x=[kmh[0], kmh[-1]], y=[relation[axle]] * 2, mode="lines",
                                         name=f"{axle}: {case.split('_')[1]} fixed relation",
                                         line=dict(color=COLOURS[k % len(COLOURS)], dash=dash),
                                         hovertemplate=f"{case.split('_')[1]} %{{y:.5g}}<extra></extra>"))
    return [layout(fig, f"{res['study']}: ideal steering relation against speed", "speed [km/h]",
                    "steer angle ratio to the first axle [-]")]
