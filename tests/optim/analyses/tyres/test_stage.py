"""The tyres stage: its figure is asked for before the stage's slow part, so that it draws while that computes."""
from pathlib import Path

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
