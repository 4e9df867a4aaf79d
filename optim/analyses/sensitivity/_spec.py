"""The ``sensitivity:`` block of a study file (pydantic, strict; ``optim.schema``'s field types)."""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from optim.schema import MAX, RANGES, Count, Name, Real, Seed, Strict, in_range, short_list


class SobolSpec(Strict):
    """Global sensitivity (SALib): ``samples`` N (power of 2; N (D + 2) model runs), uniform
    bounds of +/- ``bounds_percent`` of each parameter, or explicit ``bounds`` by label (SI)."""

    samples: Count("sobol_samples") = 1024
    seed: Seed = 1
    bounds_percent: Annotated[Real("percent"), Field(gt=0)] = 20.0
    bounds: Annotated[dict[Name, Annotated[list[Real("limit")], Field(min_length=2, max_length=2)]],
                      Field(max_length=MAX["parameters"])] = {}
    num_resamples: Count("num_resamples") = 100
    conf_level: Annotated[float, Field(ge=0.5, le=0.999)] = 0.95

    @model_validator(mode="after")
    def _physical(self) -> SobolSpec:
        for label, pair in self.bounds.items():  # mass, C[front1], x[rear1], ...: each in its quantity's range
            quantity = label.split("[", 1)[0]
            for x in pair:
                problem = in_range(quantity, x) if quantity in RANGES else None
                if problem:
                    raise ValueError(f"bounds of {label}: {problem}")
        return self


class SensitivitySpec(Strict):
    """Sensitivity of the objective and each axle's wear to the vehicle parameters (``optim.analyses.sensitivity._engine``)."""

    local: bool = True
    one_at_a_time: short_list(Real("percent")) | None = [-20.0, -10.0, 10.0, 20.0]  # per cent moves
    sobol: SobolSpec | None = None
    steer: Literal["nonzero", "all"] = "nonzero"  # which axles' steer gains are parameters
    maneuver: bool = False  # also radius (or steer input), abrasion and distance
    parameters: short_list(Name, key="parameters") | None = None  # subset of parameter labels (default: all)
    timeout_s: Real("timeout") = 3600.0  # no block of Sobol samples starts after this long (the samples done stand)
