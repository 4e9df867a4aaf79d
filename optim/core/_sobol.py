"""Scrambled Sobol' points without importing ``scipy.stats`` (0.5-1.5 s of start-up CPU, mostly the
parsing of its distributions' docstrings).

``sobol(d, n, seed)`` returns the same array, bit for bit, as
``scipy.stats.qmc.Sobol(d, scramble=True, seed=seed).random(n)`` (the 30-bit sequence of Joe and
Kuo's direction numbers, scrambled by a left linear matrix scramble and a digital shift drawn from
``numpy.random.default_rng(seed)``), and ``scale`` is ``qmc.scale``'s arithmetic. The direction
numbers are read from the file scipy ships with them. The equality is tested against scipy itself
(tests/optim/core/test_sobol.py) for several dimensions, seeds and lengths.
"""
from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import scipy
from numpy.typing import ArrayLike

BITS = 30  # scipy's default: points are multiples of 2**-30
_NUMBERS = Path(scipy.__file__).parent / "stats" / "_sobol_direction_numbers.npz"


@cache  # pure memo: the shipped direction numbers, read once
def _direction_numbers() -> tuple[np.ndarray, np.ndarray]:
    with np.load(_NUMBERS) as data:
        return data["poly"], data["vinit"]


def directions(d: int) -> np.ndarray:
    """The unscrambled direction numbers, (d, BITS) uint32: column j is the j-th bit's vector."""
    poly, vinit = _direction_numbers()
    v = np.zeros((d, BITS), dtype=np.int64)
    v[0, :] = 1
    for k in range(1, d):
        p = int(poly[k])
        m = p.bit_length() - 1  # the primitive polynomial's degree
        v[k, :m] = vinit[k, :m]
        for j in range(m, BITS):  # Bratley and Fox's recurrence
            new = int(v[k, j - m])
            for i in range(m):
                if (p >> (m - 1 - i)) & 1:
                    new ^= int(v[k, j - i - 1]) << (i + 1)
            v[k, j] = new
    return (v << np.arange(BITS - 1, -1, -1)).astype(np.uint32)


def _scrambled(d: int, seed: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Direction numbers under a random lower-triangular matrix (diagonal one) in GF(2), and the shift."""
    rng = np.random.default_rng(seed)
    shift = np.dot(rng.integers(2, size=(d, BITS), dtype=np.uint32), 2 ** np.arange(BITS, dtype=np.uint32))
    ltm = np.tril(rng.integers(2, size=(d, BITS, BITS), dtype=np.uint32)).astype(np.int64)
    ltm[:, np.arange(BITS), np.arange(BITS)] = 1
    place = np.arange(BITS - 1, -1, -1, dtype=np.uint32)  # bit i of a number counted from the most significant
    bits = ((directions(d)[:, :, None] >> place) & 1).astype(np.int64)  # (d, column, bit)
    mixed = np.einsum("dij,dcj->dci", ltm, bits) & 1
    return (mixed.astype(np.uint32) << place).sum(axis=-1, dtype=np.uint32), shift.astype(np.uint32)


def sobol(d: int, n: int, seed: int | None = None) -> np.ndarray:
    """The first n points (rows) of the scrambled Sobol' sequence in [0, 1)^d."""
    sv, shift = _scrambled(d, seed)
    k = np.arange(max(n - 1, 0))
    column = np.log2((~k & (k + 1)).astype(float)).astype(int)  # the lowest zero bit of k: the Gray code's step
    quasi = np.bitwise_xor.accumulate(np.vstack([shift[None, :], sv[:, column].T]), axis=0)
    return quasi[:n] * (1.0 / 2**BITS)


def scale(sample: np.ndarray, lower: ArrayLike, upper: ArrayLike) -> np.ndarray:
    """Points of the unit cube mapped into the box [lower, upper] (``qmc.scale``'s arithmetic)."""
    lower, upper = np.broadcast_to(lower, sample.shape[1]), np.broadcast_to(upper, sample.shape[1])
    return sample * (upper - lower) + lower
