"""The transient stage's interactive figure in report.html (plotly), from results.json."""
from __future__ import annotations

import math
from pathlib import Path
from typing import cast

import numpy as np

from optim.analyses.transient._sections import TransientSection
from optim.reporting._colours import COLOURS  # the same colour for an axle as in report.md's PNGs
from optim.web._figures import DASHES, _section, axis, cell, layout, subplots, trace, update


def transient(res: dict, folder: Path | None = None) -> list[dict]:
    """Step response at each speed: yaw rate, side slip, wear rate (per axle) and cumulative wear (per axle)."""
    data = cast("TransientSection", _section(res, "transient"))
    names = data.axles
    peak = max(max(r.peak_wear_power) / max(r.settled_wear_power) for r in data.runs)
    log_rate = peak > 5  # as the PNG: a large initial jump at low speed would flatten the rest
    fig = subplots(2, 2, ["yaw rate", "vehicle side slip", "wear rate per axle", "cumulative wear per axle"],
                   horizontal_spacing=0.1, vertical_spacing=0.14)
    for k, run in enumerate(data.runs):
        r, lab, dash = run.response, f"{run.speed * 3.6:g} km/h", DASHES[k % len(DASHES)]
        t = r.time
        for col, key in ((1, "yaw_rate"), (2, "beta")):
            fig["data"].append(trace("scatter", x=t, y=np.degrees(getattr(r, key)), mode="lines", name=lab, legendgroup=lab,
                                     showlegend=col == 1, line=dict(color=COLOURS[k % len(COLOURS)], dash=dash),
                                     hovertemplate=f"{lab}<br>t = %{{x:.3g}} s<br>%{{y:.4g}} deg{'/s' if col == 1 else ''}"
                                                   "<extra></extra>", **cell(2, 1, col)))
        power, cum = np.asarray(r.wear_power, float), np.asarray(r.cumulative_wear, float)
        top = max(run.settled_wear_power)
        for i, n in enumerate(names):
            style = dict(color=COLOURS[(i + 3) % len(COLOURS)], dash=dash)
            fig["data"].append(trace("scatter", x=t, y=power[:, i] / top, mode="lines", name=f"{n}, {lab}",
                                     legendgroup=f"{n}{lab}", line=style,
                                     hovertemplate=f"{n}, {lab}<br>t = %{{x:.3g}} s<br>%{{y:.4g}}<extra></extra>",
                                     **cell(2, 2, 1)))
            fig["data"].append(trace("scatter", x=t, y=cum[:, i], mode="lines", name=f"{n}, {lab}", legendgroup=f"{n}{lab}",
                                     showlegend=False, line=dict(style),
                                     hovertemplate=f"{n}, {lab}<br>t = %{{x:.3g}} s<br>%{{y:.5g}} N m<extra></extra>",
                                     **cell(2, 2, 2)))
    layout(fig, f"{res['study']}: response to a {math.degrees(data.steer):g} deg step steer",
           "time after the step [s]", "yaw rate [deg/s]", height=760)
    for note in fig["layout"]["annotations"]:
        note["font"]["size"] = 12
    for row, col in ((1, 2), (2, 1), (2, 2)):
        update(axis(fig, "x", row, col, 2), dict(title=dict(text="time after the step [s]")))
    update(axis(fig, "y", 1, 2, 2), dict(title=dict(text="side slip beta [deg]")))
    rate_range = [-3, math.log10(1.5 * peak)] if log_rate else None  # from 1e-3, as the PNG: the start is 0
    update(axis(fig, "y", 2, 1, 2), dict(title=dict(text="wear rate / largest settled rate [-]"),
                                         type="log" if log_rate else "linear", range=rate_range, dtick=1 if log_rate else None))
    top_cum = max(float(np.max(r.response.cumulative_wear)) for r in data.runs)
    update(axis(fig, "y", 2, 2, 2), dict(title=dict(text="cumulative wear [N m]"), type="log",
                                         range=[math.log10(top_cum) - 5, math.log10(top_cum) + 0.2], dtick=1))  # five decades: the start is 0
    return [fig]
