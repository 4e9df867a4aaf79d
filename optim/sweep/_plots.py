"""Heat maps of a sweep's objective over pairs of design variables (matplotlib, Agg)."""
from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import numpy as np

from optim.reporting._figures import figure
from optim.reporting._plots import display_unit, plt, to_png

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from numpy.typing import ArrayLike

BINS = 24


def pair_minimum(x: ArrayLike, y: ArrayLike, f: ArrayLike, x_edges: np.ndarray, y_edges: np.ndarray) -> np.ndarray:
    """Minimum of f in each (x, y) bin (NaN where a bin has no design); shape (len(y_edges)-1, len(x_edges)-1)."""
    ix = np.clip(np.searchsorted(x_edges, x, side="right") - 1, 0, len(x_edges) - 2)
    iy = np.clip(np.searchsorted(y_edges, y, side="right") - 1, 0, len(y_edges) - 2)
    grid = np.full((len(y_edges) - 1, len(x_edges) - 1), np.inf)
    np.minimum.at(grid, (iy, ix), f)
    grid[~np.isfinite(grid)] = np.nan
    return grid


def edges(values: ArrayLike, lo: float, hi: float, bins: int = BINS) -> np.ndarray:
    """Bin edges: one bin per grid level when the values sit on few levels, else ``bins`` even bins."""
    levels = np.unique(values)
    if len(levels) <= bins:
        if len(levels) == 1:
            return np.array([lo, hi])
        mid = (levels[:-1] + levels[1:]) / 2
        return np.concatenate([[levels[0] - (mid[0] - levels[0])], mid, [levels[-1] + (levels[-1] - mid[-1])]])
    return np.linspace(lo, hi, bins + 1)


@figure
def heat_maps(X: ArrayLike, f: np.ndarray, labels: Sequence[str], units: Sequence[str], bounds: Sequence[tuple[float, float]],
              best: ArrayLike | None = None, marks: Mapping[str, ArrayLike] | None = None, title: str = "") -> bytes:
    """One panel per pair of variables: the minimum objective [N m] over the other variables.

    ``X`` (n x n_variables) feasible designs, ``f`` their objective; ``best`` the best design
    (a star), ``marks`` other named designs (e.g. the IPOPT optimum, the baseline).
    """
    X = np.asarray(X, float)
    e = [edges(X[:, i], *bounds[i]) for i in range(X.shape[1])]
    pairs = list(itertools.combinations(range(X.shape[1]), 2))
    grids = [pair_minimum(X[:, i], X[:, j], f, e[i], e[j]) for i, j in pairs]
    return _draw(grids, e, (np.nanmin(f), np.nanpercentile(f, 95)), labels, units, best, marks, title)


@figure
def heat_map_grids(grids: Sequence[ArrayLike], edges_of: Sequence[ArrayLike], colour_range: tuple[float, float],
                   labels: Sequence[str], units: Sequence[str], best: ArrayLike | None = None,
                   marks: Mapping[str, ArrayLike] | None = None, title: str = "") -> bytes:
    """The same figure from minima already reduced per pair (``optim.sweep._reduce``): ``grids`` in
    ``itertools.combinations`` order of the variables, NaN where a bin holds no feasible design."""
    return _draw([np.asarray(g, float) for g in grids], edges_of, colour_range, labels, units, best, marks, title)


def _draw(grids: Sequence[np.ndarray], e: Sequence[ArrayLike], colour_range: tuple[float, float], labels: Sequence[str],
          units: Sequence[str], best: ArrayLike | None, marks: Mapping[str, ArrayLike] | None, title: str) -> bytes:
    pairs = list(itertools.combinations(range(len(labels)), 2))
    ncol = min(3, len(pairs))
    nrow = -(-len(pairs) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, 3.9 * nrow), squeeze=False)
    vmin, vmax = colour_range
    shown = [display_unit(u) for u in units]  # stiffnesses in kN/rad
    k_ = np.array([s[1] for s in shown])
    scaled = [np.asarray(ei, float) * s for ei, s in zip(e, k_)]
    star = None if best is None else np.asarray(best, float) * k_
    named = {name: np.asarray(x, float) * k_ for name, x in (marks or {}).items()}
    for ax, (i, j), grid in zip(axes.flat, pairs, grids):
        ex, ey = scaled[i], scaled[j]
        # bins without a feasible design (a constraint broken, or no steady state) show the hatched background
        ax.fill([ex[0], ex[-1], ex[-1], ex[0]], [ey[0], ey[0], ey[-1], ey[-1]], facecolor="0.9", edgecolor="0.55",
                hatch="//", lw=0, zorder=0, label="no feasible design in the bin" if np.isnan(grid).any() else None)
        im = ax.pcolormesh(ex, ey, grid, cmap="viridis", vmin=vmin, vmax=vmax, shading="flat", zorder=1)
        if star is not None:
            ax.plot(star[i], star[j], "*", ms=14, color="red", mec="white", label="best sampled", zorder=3)
        for k, (name, x) in enumerate(named.items()):
            ax.plot(x[i], x[j], "os"[k % 2], ms=8, mfc="none", mec=["cyan", "orange"][k % 2], mew=2, label=name, zorder=3)
        ax.set_xlabel(f"{labels[i]} [{shown[i][0]}]")
        ax.set_ylabel(f"{labels[j]} [{shown[j][0]}]")
        fig.colorbar(im, ax=ax, label="min objective [N m]")
    for ax in list(axes.flat)[len(pairs):]:
        ax.set_visible(False)
    handles, names = [], []
    for ax in axes.flat[:len(pairs)]:  # every label once, from whichever panel has it
        for h, n in zip(*ax.get_legend_handles_labels()):
            if n not in names:
                handles.append(h)
                names.append(n)
    if handles:
        fig.legend(handles, names, loc="upper center", ncol=len(handles), bbox_to_anchor=(0.5, 0.955), fontsize=9)
    fig.suptitle(title, y=0.995)
    top = 1.0 - 0.75 / fig.get_figheight()  # room for the title and the legend above the panels
    return to_png(fig, rect=(0, 0, 1, top))
