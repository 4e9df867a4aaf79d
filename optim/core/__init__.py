"""The core analysis of a study: what the pipeline computes before the optional stages.

- ``_design``: the design vector -> the designed vehicle (axle positions, steer, tyres; the static
  loads re-derived when an axle moves);
- ``_evaluate``: one design's per-speed, per-axle results (results.json's ``baseline`` and ``optimum``);
- ``_optimize``: the baseline, IPOPT's optimum and what follows from it (scan, compare, what lies past
  the bounds it sits on);
- ``_steering_lock``: the inner road-wheel angle each steady state needs, against each axle's lock;
- ``_tread``, ``_abrasion``, ``_life``: the tread's geometry and mass, the cited abrasion coefficients
  and the tread life per axle they give;
- ``_sobol``: scrambled Sobol' points (scipy.stats.qmc's, without its start-up cost), for the core's
  spread, the search's starts and the duty cycle's starts.

Its modules are private; the names below are re-exported, imported on first use so that importing
one module of the package does not import the others.
"""
from __future__ import annotations

from optim import _exported

_API = {
    "vehicle_at": "optim.core._design",
    "design_params": "optim.core._design",
    "evaluate_design": "optim.core._evaluate",
    "baseline_of": "optim.core._optimize",
    "optimum_of": "optim.core._optimize",
    "derived": "optim.core._optimize",
    "compare_section": "optim.core._optimize",
    "inner_wheel_angles": "optim.core._steering_lock",
    "mass_per_tyre": "optim.core._tread",
    "Abrasion": "optim.core._abrasion",
    "AxleLife": "optim.core._life",
    "life_km": "optim.core._life",
    "sobol": "optim.core._sobol",
    "scale": "optim.core._sobol",
}
__all__ = list(_API)


def __getattr__(name: str) -> object:
    return _exported(__name__, _API, name)
