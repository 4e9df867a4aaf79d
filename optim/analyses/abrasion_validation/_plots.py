"""The figure of the validation against measured abrasion (matplotlib, drawn in the figures' process)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from optim.analyses.abrasion_validation._engine import GOAL
from optim.reporting._figures import figure
from optim.reporting._plots import COLOURS, plt, to_png

if TYPE_CHECKING:
    from optim.analyses.abrasion_validation._sections import ValidationSection


@figure
def measured_against_predicted(s: ValidationSection, name: str) -> bytes:
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.8))
    lo = min(min(r.measured_mg_per_km + r.predicted_mg_per_km) for r in s.tests) * 0.6
    hi = max(max(r.measured_mg_per_km + r.predicted_mg_per_km) for r in s.tests) * 1.6
    x = np.array([lo, hi])
    ax[0].plot(x, x, "k-", lw=0.8, label="measured = predicted")
    ax[0].fill_between(x, x * (1 - GOAL), x * (1 + GOAL), color="0.85", label=f"+-{100 * GOAL:.0f} %")
    for k, r in enumerate(s.tests):
        for i, (axle, marker) in enumerate((("front", "o"), ("rear", "s"))):
            ax[0].plot(r.measured_mg_per_km[i], r.predicted_mg_per_km[i], marker, color=COLOURS[k % len(COLOURS)],
                       label=f"{r.test}, {axle}")
    ax[0].set_xscale("log")
    ax[0].set_yscale("log")
    ax[0].set_xlabel("measured abrasion per wheel [mg/km]")
    ax[0].set_ylabel(f"predicted, k = {s.coefficient_mg_per_kJ:.3g} mg/kJ [mg/km]")
    ax[0].legend(fontsize=7)
    tests = [r.test for r in s.tests]
    width = 0.38
    pos = np.arange(len(tests))
    ax[1].bar(pos - width / 2, [r.measured_ratio for r in s.tests], width, color="0.5", label="measured")
    ax[1].bar(pos + width / 2, [r.predicted_ratio for r in s.tests], width, color=COLOURS[0], label="model")
    ax[1].set_xticks(pos, tests)
    ax[1].set_ylabel("front-to-rear abrasion ratio [-]")
    ax[1].legend(fontsize=8)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(f"{name}: measured against predicted abrasion", fontsize=10)
    return to_png(fig)
