"""The objective scan knows which of its points break a constraint, and its plot shades them: the
constrained optimum then sits where the band ends, not unexplained above the curve's minimum.

Reference: the understeer gradient's closed form K = -M C1 / (C0 D1 - C1 D0) (C0 = sum C_i,
C1 = sum C_i x_i, D0 = sum C_i s_i, D1 = sum C_i x_i s_i) typed in with numpy; the bands' edges
checked against the mask by hand.
"""
from __future__ import annotations

import numpy as np

from optim import solve

# _plots.plt is pyplot (Agg), loaded on first use: bound to a name of this module, collecting it (pytest looks at
# every name for fixtures) would load matplotlib in every test worker
from optim.reporting import _plots
from optim.reporting._plots import shade_infeasible

LIMIT = 0.05
SPEC = {"study": "tight", "vehicle": {"preset": "heavy_passenger_vehicle_unequal"},
        "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [20, 60, 100]},
        "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}],
                   "constraints": [{"metric": "understeer_gradient", "max_rel_change": LIMIT}]},
        "objective": {"measure": "max_axle"}}


def test_the_scan_marks_the_designs_outside_the_handling_limit():
    res = solve(SPEC)
    s = res.scan
    axles = res.vehicle.axles
    x = np.array([a.x for a in axles])
    C = np.array([a.cornering_stiffness for a in axles])
    M = res.vehicle.mass

    def K(s2):
        steer = np.array([1.0, s2, 0.0, 0.0])
        C0, C1, D0, D1 = C.sum(), (C * x).sum(), (C * steer).sum(), (C * x * steer).sum()
        return -M * C1 / (C0 * D1 - C1 * D0)

    K0 = K(res.optimum.design_baseline["steer[front2]"])
    change = np.array([abs(K(g) / K0 - 1) for g in s.grid])
    clear = np.abs(change - LIMIT) > 1e-6  # leave out points on the limit itself
    assert np.array_equal(np.array(s.feasible)[clear], (change <= LIMIT)[clear])
    assert 0 < sum(s.feasible) < len(s.grid)  # both kinds are there
    opt = res.optimum.design["steer[front2]"]
    assert abs(K(opt) / K0 - 1) <= LIMIT + 1e-6  # the optimum is within the limit, on its edge
    assert min(np.array(s.objective)[~np.array(s.feasible)]) < res.optimum.objective  # the curve dips lower outside


def test_the_bands_cover_exactly_the_infeasible_runs():
    x = np.linspace(0.0, 1.0, 11)
    ok = np.array([0, 0, 1, 1, 1, 0, 1, 1, 1, 0, 0], bool)
    fig, ax = _plots.plt.subplots()
    shade_infeasible(ax, x, ok)
    spans = sorted((p.get_x(), p.get_x() + p.get_width()) for p in ax.patches)
    np.testing.assert_allclose(spans, [(-0.05, 0.15), (0.45, 0.55), (0.85, 1.05)], atol=1e-12)
    assert [p.get_label() for p in ax.patches][0] == "outside the study's constraints"
    _plots.plt.close(fig)
