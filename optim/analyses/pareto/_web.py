"""The Pareto stage's interactive figure in report.html (plotly), from results.json."""
from __future__ import annotations

from pathlib import Path
from typing import cast

from optim.analyses.pareto._report import handling_label
from optim.analyses.pareto._sections import FrontDesign, ParetoSection
from optim.reporting._colours import COLOURS  # the same colour for an axle as in report.md's PNGs
from optim.web._figures import _section, design_text, figure, layout, trace


def pareto_front(res: dict, folder: Path | None = None) -> list[dict]:
    """Wear against the signed handling change (the front minimises its size, so it may have a branch on
    each side of 0), as the PNG."""
    p = cast("ParetoSection", _section(res, "pareto"))
    names = [a["name"] for a in res["vehicle"]["axles"]]
    xlabel = handling_label(p, signed=True)
    hx = "handling change %{x:+.4g} %"
    # trials on the front (and repeats of a front design: samplers re-ask designs) are the front's points
    on_front = {(r.wear, r.handling_change_signed_percent) for r in p.front}
    feas = [t for t in p.trials if t.feasible and (t.wear, t.handling_change_signed_percent) not in on_front]
    fig = figure(trace("scatter", x=[t.handling_change_signed_percent for t in feas], y=[t.wear for t in feas],
                               mode="markers", name="other feasible trials", marker=dict(size=5, color="#bbbbbb"),
                               text=[f"trial {t.number}<br>" + design_text(t.design) for t in feas],
                               hovertemplate="%{text}<br>wear %{y:.6g} N m<br>" + hx + "<extra></extra>"))
    front = sorted(p.front, key=lambda r: r.handling_change_signed_percent)

    def hover(r: FrontDesign) -> str:
        axles = "".join(f"<br>{n}: {w:.5g} N m" for n, w in zip(names, r.axle_wear))
        return f"Pareto design, trial {r.number}<br>" + design_text(r.design) + (
            "<br>wear per axle:" + axles if axles else "")

    fig["data"].append(trace("scatter", x=[r.handling_change_signed_percent for r in front], y=[r.wear for r in front],
                             mode="markers", name="Pareto front",
                             marker=dict(size=8, color=COLOURS[0]), line=dict(color=COLOURS[0]), text=[hover(r) for r in front],
                             hovertemplate="%{text}<br>objective %{y:.6g} N m<br>" + hx + "<extra></extra>"))
    marks = {"baseline": p.baseline}
    if p.optimum is not None:
        marks["single-objective optimum (IPOPT)"] = p.optimum
    for k, (name, m) in enumerate(marks.items()):
        fig["data"].append(trace("scatter", x=[m.handling_change_signed_percent], y=[m.wear], mode="markers", name=name,
                                 marker=dict(size=14, symbol=["star", "square"][k % 2], color=COLOURS[k + 1]),
                                 hovertemplate=f"{name}<br>wear %{{y:.6g}} N m<br>{hx}<extra></extra>"))
    bad = [t for t in p.trials if t.feasible is False]
    if bad:
        fig["data"].append(trace("scatter", x=[t.handling_change_signed_percent for t in bad], y=[t.wear for t in bad], mode="markers",
                                 name="infeasible trials (outside the constraints)",
                                 marker=dict(size=5, symbol="x", color=COLOURS[1], opacity=0.5),
                                 text=[f"trial {t.number} (infeasible)<br>" + design_text(t.design) for t in bad],
                                 hovertemplate="%{text}<br>wear %{y:.6g} N m<br>" + hx + "<extra></extra>"))
    return [layout(fig, f"{res['study']}: wear against handling (hover: design and wear per axle)", xlabel,
                   "wear objective [N m]")]
