"""The transient stage's PNG figure (matplotlib): the step response at each speed."""
from __future__ import annotations

import math

import numpy as np

from optim.analyses.transient._sections import TransientSection
from optim.reporting._figures import figure
from optim.reporting._plots import COLOURS, plt, to_png

STYLES = ["-", "--", ":", "-."]  # one line style per speed


@figure
def figure_of(data: TransientSection, study_name: str) -> bytes:
    """``transient.png``: yaw rate, side slip, each axle's wear rate and cumulative wear at each speed."""
    names = data.axles
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5))
    for k, run in enumerate(data.runs):
        r = run.response
        t = np.array(r.time)
        lab = f"{run.speed * 3.6:g} km/h"
        style = STYLES[k % len(STYLES)]
        ax[0, 0].plot(t, np.degrees(r.yaw_rate), style, color=COLOURS[k % len(COLOURS)], label=lab)
        ax[0, 1].plot(t, np.degrees(r.beta), style, color=COLOURS[k % len(COLOURS)], label=lab)
        power = np.array(r.wear_power)
        top = max(run.settled_wear_power)
        cum = np.array(r.cumulative_wear)
        for i, n in enumerate(names):
            ax[1, 0].plot(t, power[:, i] / top, style, color=COLOURS[(i + 3) % len(COLOURS)], label=f"{n}, {lab}")
            ax[1, 1].plot(t, cum[:, i], style, color=COLOURS[(i + 3) % len(COLOURS)], label=f"{n}, {lab}")
    ax[0, 0].set_ylabel("yaw rate [deg/s]")
    ax[0, 1].set_ylabel("vehicle side slip beta [deg]")
    peak = max(max(run.peak_wear_power) / max(run.settled_wear_power) for run in data.runs)
    if peak > 5:  # a large initial jump (low speed) would flatten everything else
        ax[1, 0].set_yscale("log")
        ax[1, 0].set_ylim(bottom=1e-3)
    ax[1, 0].set_ylabel("wear rate / largest settled rate\nat that speed [-]" + (" (log scale)" if peak > 5 else ""))
    ax[1, 1].set_ylabel("cumulative wear [N m] (log scale)")
    ax[1, 1].set_yscale("log")
    for a in ax.ravel():
        a.set_xlabel("time after the step [s]")
        a.grid(True, alpha=0.3)
    ax[0, 0].legend(fontsize=8)
    ax[0, 1].legend(fontsize=8)
    ax[1, 0].legend(fontsize=7, ncol=2)
    ax[1, 1].legend(fontsize=7, ncol=2)
    fig.suptitle(f"{study_name}: response to a {math.degrees(data.steer):g} deg step steer", fontsize=10)
    return to_png(fig)
