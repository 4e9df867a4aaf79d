"""Sampler name -> optuna sampler. Each entry: ``make(space, seed, trials)``.

``space`` maps each optuna parameter name to its (lower, upper) bounds.
Handling constraints reach the samplers that support them (TPE) as each
trial's constraint value (``Trial.set_constraint``, optuna's constraints
support; <= 0 feasible); the others sample without them and their
infeasible trials are only marked (never chosen as best).
Adding a sampler means adding a function and an entry in ``SAMPLERS``.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import optuna

# optuna is imported in each sampler, not here, for start-up time: the study schema names the samplers from
# SAMPLERS, and optuna would add about half a second (python -X importtime) to loading any study


def tpe(space: dict[str, tuple[float, float]], seed: int | None, trials: int) -> optuna.samplers.BaseSampler:
    """Tree-structured Parzen estimator, multivariate (the variables interact)."""
    import optuna  # start-up time: see above

    return optuna.samplers.TPESampler(seed=seed, multivariate=True)


def cmaes(space: dict[str, tuple[float, float]], seed: int | None, trials: int) -> optuna.samplers.BaseSampler:
    """CMA-ES (needs the ``cmaes`` package); optuna's CmaEsSampler takes no constraints."""
    import optuna  # start-up time: see above

    return optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False)


def random(space: dict[str, tuple[float, float]], seed: int | None, trials: int) -> optuna.samplers.BaseSampler:
    import optuna  # start-up time: see above

    return optuna.samplers.RandomSampler(seed=seed)


def grid_axes(space: dict[str, tuple[float, float]], trials: int) -> dict:
    """Evenly spaced values per variable, n per axis with n^k >= trials + 1.

    One point more than the trials needs: optuna's GridSampler stops the
    study when its grid is used up, the trial count should stop it instead.
    """
    k = len(space)
    n = max(2, math.ceil((trials + 1) ** (1.0 / k) - 1e-9))
    while n**k < trials + 1:
        n += 1
    return {name: np.linspace(lo, hi, n).tolist() for name, (lo, hi) in space.items()}


def grid(space: dict[str, tuple[float, float]], seed: int | None, trials: int) -> optuna.samplers.BaseSampler:
    import optuna  # start-up time: see above

    return optuna.samplers.GridSampler(grid_axes(space, trials), seed=seed)


SAMPLERS = {"tpe": tpe, "cmaes": cmaes, "random": random, "grid": grid}
NEEDS = {"cmaes": "cmaes"}  # sampler -> Python package it imports


def availability(name: str) -> str | None:
    """None if the sampler can run here, else why not (checked when the study is loaded)."""
    package = NEEDS.get(name)
    if package is None:
        return None
    try:
        __import__(package)
    except ImportError:
        return f"sampler '{name}' needs the Python package '{package}' (pip install {package})"
    return None


def make(name: str, space: dict[str, tuple[float, float]], seed: int | None, trials: int) -> optuna.samplers.BaseSampler:
    return SAMPLERS[name](space, seed, trials)
