"""What a reduced sweep keeps of its designs (``Reduction``) and its log histograms (``LogHistogram``).

Shared by the numpy reference (``optim.sweep._reduce``) and the fused C reducer (``optim.sweep._fused``).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

MANTISSA_BITS = 8  # log-histogram bins of relative width 2^-8
SHIFT = 52 - MANTISSA_BITS
QUANTILE_RTOL = 2.0 ** -(MANTISSA_BITS + 1)  # a bin's geometric middle is within this of any value in it
QUANTILES = (0.001, 0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99, 0.999)
COUNTS = ("designs", "feasible", "no_steady_state", "constraint_broken", "objective_not_finite")


# ---------------------------------------------------------------- log histograms
def log_keys(x: np.ndarray) -> np.ndarray:
    """Bin keys of positive finite float64 values: their bits without the low mantissa bits (monotonic)."""
    return np.ascontiguousarray(x, dtype=np.float64).view(np.int64) >> SHIFT


def key_bounds(keys: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper value of the bins ``keys``."""
    keys = np.asarray(keys, np.int64)
    return (keys << SHIFT).view(np.float64), ((keys + 1) << SHIFT).view(np.float64)


@dataclass
class LogHistogram:
    """Counts of positive values in log bins (``start`` the first bin's key), plus the rest."""

    start: int = 0
    counts: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    nonpositive: int = 0
    nonfinite: int = 0

    @classmethod
    def of(cls, x: np.ndarray) -> LogHistogram:
        x = np.asarray(x, float).ravel()
        finite = np.isfinite(x)
        pos = x[finite & (x > 0)]
        h = cls(nonpositive=int(np.count_nonzero(finite & (x <= 0))), nonfinite=int(x.size - np.count_nonzero(finite)))
        if pos.size:
            k = log_keys(pos)
            h.start = int(k.min())
            h.counts = np.bincount(k - h.start).astype(np.int64)
        return h

    def merge(self, other: LogHistogram) -> LogHistogram:
        if not other.counts.size:
            counts, start = self.counts, self.start
        elif not self.counts.size:
            counts, start = other.counts, other.start
        else:
            start = min(self.start, other.start)
            stop = max(self.start + self.counts.size, other.start + other.counts.size)
            counts = np.zeros(stop - start, np.int64)
            counts[self.start - start:self.start - start + self.counts.size] += self.counts
            counts[other.start - start:other.start - start + other.counts.size] += other.counts
        return LogHistogram(start, counts, self.nonpositive + other.nonpositive, self.nonfinite + other.nonfinite)

    @property
    def n(self) -> int:
        return int(self.counts.sum())

    def quantiles(self, qs: Sequence[float] = QUANTILES) -> list[float | None]:
        """Quantiles of the positive values (numpy's 'inverted_cdf': the smallest value with F(x) >= q),
        each within ``QUANTILE_RTOL`` relative: the geometric middle of the bin holding it."""
        n = self.n
        if not n:
            return [None] * len(qs)
        cum = np.cumsum(self.counts)
        out: list[float | None] = []
        for q in qs:
            i = int(np.searchsorted(cum, max(1, int(np.ceil(q * n))), side="left"))
            lo, hi = key_bounds([self.start + i])
            out.append(float(np.sqrt(lo[0] * hi[0])))
        return out

    def coarse(self, bins: int = 40) -> dict:
        """The histogram on ``bins`` equal log-width bins from the smallest to the largest value (for a figure)."""
        if not self.n:
            return {"edges": [], "counts": []}
        nz = np.flatnonzero(self.counts)
        lo = key_bounds([self.start + nz[0]])[0][0]
        hi = key_bounds([self.start + nz[-1]])[1][0]
        e = np.geomspace(lo, hi, bins + 1)
        mid = np.sqrt(np.prod(key_bounds(self.start + nz), axis=0))
        counts = np.bincount(np.clip(np.searchsorted(e, mid, side="right") - 1, 0, bins - 1), self.counts[nz], bins)
        return {"edges": e.tolist(), "counts": counts.astype(np.int64).tolist()}


# ---------------------------------------------------------------- a chunk's reduction
@dataclass
class Reduction:
    """What a reduced sweep keeps; ``merge`` of the reductions of chunks is the reduction of their union."""

    k: int
    pairs: list[tuple[int, int]]  # (i, j) variable pairs of the heat maps
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(COUNTS, 0))
    best_index: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    best_objective: np.ndarray = field(default_factory=lambda: np.zeros(0))
    best_design: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # n x variables (empty() gives it its width)
    best_understeer: np.ndarray = field(default_factory=lambda: np.zeros(0))
    heat: list[np.ndarray] = field(default_factory=list)  # per pair: (len(ey)-1) x (len(ex)-1) minima (inf: no feasible design)
    objective_hist: LogHistogram = field(default_factory=LogHistogram)
    wear_hist: list[LogHistogram] = field(default_factory=list)  # per axle
    resolved: int = 0  # saturating tyres: designs solved by the robust graph, not the fast Newton pass (optim.sweep._saturating)

    def merge(self, o: Reduction) -> Reduction:
        counts = {key: self.counts[key] + o.counts[key] for key in self.counts}
        idx = np.concatenate([self.best_index, o.best_index])
        obj = np.concatenate([self.best_objective, o.best_objective])
        order = np.lexsort((idx, obj))[: self.k]
        design = np.concatenate([self.best_design, o.best_design])
        und = np.concatenate([self.best_understeer, o.best_understeer])
        return Reduction(self.k, self.pairs, counts, idx[order], obj[order], design[order], und[order],
                         [np.minimum(a, b) for a, b in zip(self.heat, o.heat)],
                         self.objective_hist.merge(o.objective_hist),
                         [a.merge(b) for a, b in zip(self.wear_hist, o.wear_hist)], self.resolved + o.resolved)
