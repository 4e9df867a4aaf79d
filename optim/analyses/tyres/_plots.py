"""The tyres stage's figure: each axle's force-slip curves with the operating points (matplotlib)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from models.axles import on_tyre_model, tyre_of
from optim.reporting._figures import figure
from optim.reporting._plots import COLOURS, plt, to_png

if TYPE_CHECKING:
    from collections.abc import Sequence

    from models.vehicle import Vehicle
    from optim.analyses.tyres._sections import PointComparison


def curves(vehicle: Vehicle, speeds: Sequence[float], base: PointComparison) -> dict:
    """Per axle: per-tyre force-slip curves (static, outer, inner load at the fastest point) and the operating
    points of ``base`` (the baseline's under both tyre models) at ``speeds`` [m/s]."""
    # here, not at the top: the figure process imports this module to draw, and needs none of the stage's engine
    from optim.analyses.tyres._engine import linear_tyre

    sat = on_tyre_model(vehicle, "magic_formula")
    lin = on_tyre_model(vehicle, "linear")
    j = len(speeds) - 1
    ok = [k for k, s in enumerate(base.magic_formula.steady_state) if s]
    j = ok[-1] if ok else j
    axles = []
    for i, (a_sat, a_lin) in enumerate(zip(sat.axles, lin.axles)):
        half = a_sat.tyres / 2
        amax = max(0.14, 1.5 * max(abs(base.magic_formula.slip_angles[k][i]) for k in range(len(speeds))))
        alpha = np.linspace(-amax, amax, 401)
        loads = {"static": a_sat.load / a_sat.tyres, "outer": base.magic_formula.tyre_loads_outer[j][i],
                 "inner": base.magic_formula.tyre_loads_inner[j][i]}
        # one call per curve on the 401 slip angles: each point's operations, the same numbers as point by point
        curves = {k: np.array(tyre_of(a_sat).lateral_force(alpha, fz), float).ravel().tolist() for k, fz in loads.items()}
        axles.append({
            "name": a_sat.name, "alpha": alpha.tolist(), "curves": curves, "loads": loads, "speed_index": j,
            "linear": (-linear_tyre(a_lin).stiffness * alpha).tolist(),
            "points_linear": [(base.linear.slip_angles[k][i], base.linear.lateral_forces[k][i] / (2 * half))
                              for k in range(len(speeds))],
            "points_magic_formula": [(base.magic_formula.slip_angles[k][i], base.magic_formula.lateral_forces[k][i] / (2 * half))
                                     for k in range(len(speeds)) if base.magic_formula.steady_state[k]],
        })
    return {"axles": axles, "speeds_kmh": [v * 3.6 for v in speeds]}


@figure
def force_slip_figure(curves: dict, title: str) -> bytes:
    axles = curves["axles"]
    n = len(axles)
    fig, axs = plt.subplots(1, n, figsize=(3.6 * n, 3.8), squeeze=False)
    for i, (ax, a) in enumerate(zip(axs[0], axles)):
        deg = np.degrees(a["alpha"])
        ax.plot(deg, np.array(a["linear"]) / 1e3, ":", color="0.4", label="linear")
        loads = []
        for k, style in (("static", "-"), ("outer", "--"), ("inner", "-.")):
            loads += ax.plot(deg, np.array(a["curves"][k]) / 1e3, style, color=COLOURS[0],
                             label=f"Magic Formula, {k} {a['loads'][k] / 1e3:.1f} kN")
        for key, marker, colour in (("points_linear", "s", COLOURS[1]), ("points_magic_formula", "o", COLOURS[2])):
            if a[key]:
                pa, pf = np.array(a[key]).T
                ax.plot(np.degrees(pa), pf / 1e3, marker, color=colour, ms=4, ls="none",
                        label="operating points, " + ("linear" if key == "points_linear" else "saturating") + " (mean per tyre)")
        ax.set_xlabel("slip angle alpha [deg]")
        ax.set_ylabel("lateral force per tyre Fy [kN]")
        ax.set_title(a["name"])
        ax.grid(True, alpha=0.3)
        # every axle carries its own loads; the first panel also explains the other lines
        ax.legend(handles=None if i == 0 else loads, fontsize=6)
    fig.suptitle(f"{title}: force-slip curves per tyre (outer/inner at the fastest steady point)", fontsize=9)
    return to_png(fig)
