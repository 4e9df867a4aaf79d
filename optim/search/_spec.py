"""The ``search:`` block of a study file (pydantic, strict; ``optim.schema``'s field types)."""
from __future__ import annotations

from typing import Literal

from optim.schema import Count, Real, Seed, Strict
from optim.search._samplers import SAMPLERS


class SearchSpec(Strict):
    """Global search around the IPOPT optimum (``optim.search._stage``)."""

    trials: Count("trials") = 200  # COMPLETE optuna trials to reach
    timeout: Real("timeout") | None = None  # s, per run (a resumed run gets its own)
    sampler: Literal[tuple(SAMPLERS)] = "tpe"
    multistart: Count("multistart", 0) = 8  # IPOPT starts spread over the bounds
    spread: Literal["sobol", "lhs"] = "sobol"  # how the multistart starts are spread (scipy.stats.qmc)
    polish: Count("polish", 0) = 3  # best optuna trials polished by IPOPT
    grid_points: Count("grid_points", 3) | None = None  # per variable, 1-2 variable studies
    seed: Seed = 1  # samplers and multistart starts: a one-worker search is repeatable; --seed takes precedence
