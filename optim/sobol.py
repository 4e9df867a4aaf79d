"""Scrambled Sobol' points without importing ``scipy.stats`` (about 1 s of start-up, mostly docstring parsing).

``sample(d, n, seed)`` is, bit for bit, ``scipy.stats.qmc.Sobol(d, scramble=True, seed=seed).random(n)``
(30 bits, Joe-Kuo direction numbers as scipy ships them, linear matrix scrambling plus a digital shift
drawn from ``numpy.random.default_rng(seed)``); ``scale`` is ``qmc.scale``. The
reports' samples (objective spread, multistart starts, search grids) are therefore the same points
as scipy's, which the tests check.
"""
from __future__ import annotations

import importlib.util
from functools import lru_cache
from pathlib import Path

import numpy as np

BITS = 30


@lru_cache(maxsize=1)
def _direction_numbers() -> tuple[np.ndarray, np.ndarray]:
    """(poly, vinit) from scipy's data file, read without running ``scipy/stats/__init__.py``."""
    root = Path(importlib.util.find_spec("scipy").origin).parent
    with np.load(root / "stats" / "_sobol_direction_numbers.npz") as f:
        return f["poly"], f["vinit"]


def _direction_matrix(d: int) -> np.ndarray:
    """The d x BITS direction numbers, each scaled to BITS bits (Bratley and Fox's recurrence)."""
    v = np.zeros((d, BITS), dtype=np.uint64)
    if d == 0:
        return v
    poly, vinit = _direction_numbers()
    if d > len(poly):
        raise ValueError(f"at most {len(poly)} dimensions")
    v[0, :] = 1
    for k in range(1, d):
        p = int(poly[k])
        m = p.bit_length() - 1
        v[k, :m] = vinit[k, :m]
        for j in range(m, BITS):
            new = int(v[k, j - m])
            for i in range(m):
                if (p >> (m - 1 - i)) & 1:
                    new ^= int(v[k, j - i - 1]) << (i + 1)
            v[k, j] = new
    return v << np.arange(BITS - 1, -1, -1, dtype=np.uint64)


def _parity(x: np.ndarray) -> np.ndarray:
    x = x.copy()
    for shift in (32, 16, 8, 4, 2, 1):
        x ^= x >> np.uint64(shift)
    return x & np.uint64(1)


def sample(d: int, n: int, seed: int | None = None) -> np.ndarray:
    """n scrambled Sobol' points in [0, 1)^d (rows), as scipy's ``qmc.Sobol(d, seed=seed).random(n)``."""
    rng = np.random.default_rng(seed)
    v = _direction_matrix(d)
    shift = rng.integers(0, 2, size=(d, BITS), dtype=np.uint32).astype(np.uint64) @ (
        np.uint64(1) << np.arange(BITS, dtype=np.uint64))
    ltm = np.tril(rng.integers(0, 2, size=(d, BITS, BITS), dtype=np.uint32)).astype(np.uint64)
    ltm[:, np.arange(BITS), np.arange(BITS)] = 1
    # row p of each lower-triangular matrix as a BITS-bit number (its first column the highest bit)
    rows = ltm @ (np.uint64(1) << np.arange(BITS - 1, -1, -1, dtype=np.uint64))  # (d, BITS)
    # the scrambled direction number j: bit (BITS-1-p) is the parity of row p AND v_j
    bits = _parity(rows[:, :, None] & v[:, None, :])  # (d, p, j)
    weights = np.uint64(1) << np.arange(BITS - 1, -1, -1, dtype=np.uint64)
    v = np.einsum("dpj,p->dj", bits, weights).astype(np.uint64)
    out = np.empty((n, d), dtype=np.float64)
    if n == 0:
        return out
    quasi = shift.copy()
    out[0] = quasi * (1.0 / 2 ** BITS)
    for i in range(n - 1):  # Gray-code order: flip the direction number of the lowest zero bit of i
        low = (~i & (i + 1)).bit_length() - 1
        quasi ^= v[:, low]
        out[i + 1] = quasi * (1.0 / 2 ** BITS)
    return out


def scale(unit: np.ndarray, lower, upper) -> np.ndarray:
    """Points of the unit cube onto the box [lower, upper] (as ``qmc.scale``)."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    return np.asarray(unit) * (upper - lower) + lower
