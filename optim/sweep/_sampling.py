"""Design samples of a sweep over the variables' bounds (scipy.stats.qmc, numpy).

``grid``: full factorial of ``levels`` evenly spaced values per variable (bounds included);
``lhs``: Latin hypercube (``qmc.LatinHypercube``); ``sobol``: scrambled Sobol sequence
(``qmc.Sobol(scramble=True)``). Random methods are reproducible from ``seed``.
"""
from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike


def grid_levels(n_variables: int, points: int | None, levels: int | Sequence[int] | None) -> list[int]:
    """Levels per variable: ``levels`` (one int for all, or one per variable), else round(points^(1/n))."""
    if levels is not None:
        return [int(v) for v in levels] if isinstance(levels, Sequence) else [int(levels)] * n_variables
    if points is None:  # the sweep block's validator requires points or levels for a grid
        raise ValueError("a grid needs points or levels")
    per = max(2, int(round(points ** (1.0 / n_variables))))
    return [per] * n_variables


def samples(method: str, bounds: ArrayLike, points: int | None = None, levels: int | Sequence[int] | None = None,
            seed: int = 0) -> np.ndarray:
    """Designs as an (n_designs, n_variables) array within ``bounds`` [(lower, upper), ...]."""
    b = np.asarray(bounds, float)
    lo, hi = b[:, 0], b[:, 1]
    n = len(b)
    if method == "grid":
        axes = [np.linspace(a, b, k) for a, b, k in zip(lo, hi, grid_levels(n, points, levels))]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.column_stack([m.ravel() for m in mesh])
    from scipy.stats import qmc  # here: scipy.stats costs 0.5 s to import

    if method == "lhs":
        unit = qmc.LatinHypercube(n, rng=seed).random(points)
    elif method == "sobol":
        with warnings.catch_warnings():  # n not a power of 2: balance is slightly off, still valid
            warnings.simplefilter("ignore", UserWarning)
            unit = qmc.Sobol(n, scramble=True, rng=seed).random(points)
    else:
        raise KeyError(method)
    return qmc.scale(unit, lo, hi)
