"""The ``pareto:`` block of a study file.

Study block::

    pareto: {handling: understeer_gradient_change | yaw_rate_gain_change,
             speed_kmh: 60,          # yaw_rate_gain_change only
             trials: 300, sampler: nsga2 | motpe, seed: 1}

The block's seed (default 1) makes the run repeatable; the CLI's ``--seed``
(``ctx.options.seed``, where given) takes precedence.
"""
from __future__ import annotations

from typing import Literal

from pydantic import model_validator

from optim.schema import Count, Real, Seed, Strict


class ParetoSpec(Strict):
    """Multi-objective search: wear against the relative change of a handling metric from the baseline."""

    handling: Literal["understeer_gradient_change", "yaw_rate_gain_change"]
    speed_kmh: Real("speed_kmh") | None = None
    trials: Count("trials") = 300
    timeout_s: Real("timeout") = 3600.0  # no trial starts after this long (the trials done stand)
    sampler: Literal["nsga2", "motpe"] = "nsga2"
    seed: Seed = 1  # the CLI's --seed, where given, takes precedence

    @model_validator(mode="after")
    def _speed(self) -> ParetoSpec:
        if self.handling == "yaw_rate_gain_change" and self.speed_kmh is None:
            raise ValueError("yaw_rate_gain_change needs speed_kmh")
        if self.handling != "yaw_rate_gain_change" and self.speed_kmh is not None:
            raise ValueError(f"speed_kmh is only for yaw_rate_gain_change (handling is {self.handling})")
        return self
