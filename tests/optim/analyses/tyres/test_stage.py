"""The tyres stage: its figure is asked for before the stage's slow part, so that it draws while that computes."""
from pathlib import Path

import numpy as np

from optim import Caches
from optim.analyses.tyres import _stage as tyres
from optim.core import _optimize as optimize
from optim.pipeline import load_study
from optim.stages import RunContext

ROOT = Path(__file__).resolve().parents[4]


def test_the_figure_is_asked_for_before_the_reoptimisations_and_the_bounds(monkeypatch, tmp_path):
    """The figure draws the baseline's operating points only: asked before the re-optimisations under both tyre
    models and the convex bounds (cvxpy's import), the figure process draws it while they compute. The figure
    asked is the one the stage returns, from the same curves as the section's baseline."""
    study = load_study(ROOT / "studies" / "heavy_passenger_vehicle.yaml")
    caches = Caches()
    # the baseline and the IPOPT optimum: all the stage reads of the core
    core = optimize.baseline_of(study, caches).replace(optimum=optimize.optimum_of(study, spread=False, caches=caches))
    order = []
    asked = {}

    def figure(curves, title):
        order.append("figure")
        asked["curves"] = curves
        return b"png"

    def recorded(name):
        real = getattr(tyres, name)

        def call(*a, **k):
            order.append(name)
            return real(*a, **k)
        return call

    for name in ("reoptimise", "bounds"):
        monkeypatch.setattr(tyres, name, recorded(name))
    monkeypatch.setattr(tyres, "force_slip_figure", figure)
    result = tyres.run(study, core, RunContext(out=tmp_path, caches=caches))
    assert order[0] == "figure" and {"reoptimise", "bounds"} <= set(order[1:])
    assert result.figures == {"tyres.png": b"png"}
    assert asked["curves"] == tyres.curves(study.vehicle, study.maneuver.speeds, result.data.baseline)


def pac2002_fy(c, alpha, fz):
    """PAC2002 pure lateral force of one tyre, camber 0, written out here with numpy from the .tir coefficients."""
    fz0 = c.FNOMIN * c.LFZO
    dfz = (fz - fz0) / fz0
    ky = c.PKY1 * fz0 * np.sin(2 * np.arctan(fz / (c.PKY2 * fz0))) * c.LKY
    mu = (c.PDY1 + c.PDY2 * dfz) * c.LMUY
    alpha_y = alpha + (c.PHY1 + c.PHY2 * dfz) * c.LHY
    cy, dy = c.PCY1 * c.LCY, mu * fz
    ey = (c.PEY1 + c.PEY2 * dfz) * (1 - c.PEY3 * np.sign(alpha_y)) * c.LEY
    x = ky / (cy * dy) * alpha_y
    return dy * np.sin(cy * np.arctan(x - ey * (x - np.arctan(x)))) + fz * (c.PVY1 + c.PVY2 * dfz) * c.LVY * c.LMUY


def test_the_force_slip_curves_are_the_magic_formula_at_each_load():
    """Each curve of the figure is the tyre file's Magic Formula at its load (written out here), and every point
    is what the tyre gives for that point alone (one call per curve, the same numbers)."""
    from models.axles import on_tyre_model, tyre_of
    from optim.analyses.tyres._engine import point_table

    study = load_study(ROOT / "studies" / "heavy_passenger_vehicle.yaml")
    got = tyres.curves(study.vehicle, study.maneuver.speeds, point_table(study.vehicle, study.maneuver))
    sat = on_tyre_model(study.vehicle, "magic_formula")
    for axle, row in zip(sat.axles, got["axles"]):
        tyre = tyre_of(axle)
        alpha = np.array(row["alpha"])
        assert len(alpha) == 401 and -alpha[0] == alpha[-1] >= 0.14
        assert row["loads"]["static"] == axle.load / axle.tyres
        assert row["loads"]["outer"] > row["loads"]["static"] > row["loads"]["inner"] > 0  # the fastest point's
        for name, fz in row["loads"].items():
            curve = np.array(row["curves"][name])
            assert np.allclose(curve, pac2002_fy(tyre.c, alpha, fz), rtol=1e-12, atol=1e-9 * fz)
            assert curve[::40].tolist() == [float(tyre.lateral_force(a, fz)) for a in alpha[::40]]
            assert curve[0] > 0 > curve[-1]  # F about -C alpha: the force opposes the slip
