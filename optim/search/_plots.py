"""Figures of the search: trial history and, for one or two variables, the dense grid."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from optim.reporting._figures import figure
from optim.reporting._plots import COLOURS, display_unit, plt, to_png

if TYPE_CHECKING:
    from matplotlib.axes import Axes

MARKS = "*sDP^v"


@figure
def search_figure(history: dict, grid: dict | None, optima: dict, f_best: float, title: str) -> bytes:
    """Left: objective against trial number with best so far; right (1-2 variables): the grid.

    ``history``: numbers, values (nan for failed), feasible (bool), params (list of dicts);
    ``optima``: label -> (design dict, objective) marked on the grid panel.
    """
    panels = 2 if grid else 1
    fig, axes = plt.subplots(1, panels, figsize=(7.0 * panels, 4.8), squeeze=False)
    ax = axes[0, 0]
    n = np.asarray(history["numbers"])
    f = np.asarray(history["values"], float)
    ok = np.asarray(history["feasible"], bool)
    done = np.isfinite(f)
    ax.plot(n[done & ok], f[done & ok], ".", ms=4, color=COLOURS[0], label="trial (feasible)")
    if np.any(done & ~ok):
        ax.plot(n[done & ~ok], f[done & ~ok], "x", ms=4, color="0.55", label="trial (breaks a constraint)")
    if np.any(~done):
        ax.plot(n[~done], np.full((~done).sum(), np.nanmax(f) if done.any() else f_best), "v", ms=4,
                color=COLOURS[3], label="trial without an answer (no steady state)")
    best = np.minimum.accumulate(np.where(done & ok, f, np.inf))
    shown = np.isfinite(best)
    ax.step(n[shown], best[shown], where="post", color=COLOURS[1], lw=1.8, label="best so far")
    ax.axhline(f_best, color="k", ls="--", lw=1, label=f"reported optimum {f_best:.6g}")
    if done.any():
        lo, hi = f_best, np.nanpercentile(f[done], 90)
        ax.set_ylim(lo - 0.05 * (hi - lo + 1e-12 * abs(lo)), hi + 0.05 * (hi - lo))
    ax.set_xlabel("trial number")
    ax.set_ylabel("objective [N m]")
    ax.set_title(f"{title}: optuna trials")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if grid:
        ax = axes[0, 1]
        grid, params, optima = _displayed(grid, history["params"], optima)
        names = grid["variables"]
        if len(names) == 1:
            x = np.asarray(grid["axes"][0])
            g = np.asarray(grid["objective"], float)
            feas = np.asarray(grid["feasible"], bool)
            ax.plot(x, np.where(feas, g, np.nan), "-", color=COLOURS[0], lw=1.2, label=f"grid, {x.size} points")
            if not feas.all():
                ax.plot(x, np.where(~feas, g, np.nan), ":", color="0.55", lw=1.2, label="grid (breaks a constraint)")
            px = np.array([p.get(names[0], np.nan) for p in params], float)
            ax.plot(px[done], f[done], ".", ms=3, color=COLOURS[2], alpha=0.6, label="optuna trials")
            for k, (label, (design, value)) in enumerate(optima.items()):
                ax.plot([design[names[0]]], [value], MARKS[k % len(MARKS)], ms=10 - k, mfc="none", mew=1.6,
                        color=COLOURS[(k + 3) % len(COLOURS)], label=f"{label}: {design[names[0]]:.6g}", clip_on=False, zorder=5)
            ax.set_xlabel(f"{names[0]} [{grid['units'][0]}]")
            ax.set_ylabel("objective [N m]")
            ax.set_ylim(*_zoom(g[feas] if feas.any() else g, f_best))
            _inset(ax, x, np.where(feas, g, np.nan), px[done], f[done], optima, names[0])
        else:
            x, y = (np.asarray(a) for a in grid["axes"])
            g = np.asarray(grid["objective"], float)
            feas = np.asarray(grid["feasible"], bool)
            levels = np.quantile(g[np.isfinite(g)], np.linspace(0, 1, 16))
            cs = ax.contourf(x, y, g.T, levels=np.unique(levels), cmap="viridis")
            fig.colorbar(cs, ax=ax, label="objective [N m]")
            if not feas.all():
                ax.contourf(x, y, (~feas).T.astype(float), levels=[0.5, 1.5], colors="none", hatches=["//"])
                ax.fill([], [], facecolor="none", edgecolor="0.3", hatch="//", label="infeasible (breaks a constraint)")
            px = np.array([[p.get(names[0], np.nan), p.get(names[1], np.nan)] for p in params], float)
            ax.plot(px[:, 0], px[:, 1], ".", ms=3, color="w", alpha=0.7, label="optuna trials")
            for k, (label, (design, _value)) in enumerate(optima.items()):
                ax.plot([design[names[0]]], [design[names[1]]], MARKS[k % len(MARKS)], ms=11 - k, mfc="none", mew=1.6,
                        color=COLOURS[(k + 3) % len(COLOURS)], label=label, clip_on=False, zorder=5)
            ax.set_xlabel(f"{names[0]} [{grid['units'][0]}]")
            ax.set_ylabel(f"{names[1]} [{grid['units'][1]}]")
        ax.set_title(f"{title}: dense grid")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    return to_png(fig)


def _displayed(grid: dict, params: list[dict], optima: dict) -> tuple[dict, list[dict], dict]:
    """Grid, trial parameters and optima with every axis in its display unit (``optim.reporting._plots.display_unit``)."""
    factors = {name: display_unit(unit) for name, unit in zip(grid["variables"], grid["units"])}
    if all(f == 1.0 for _, f in factors.values()):
        return grid, params, optima
    grid = dict(grid, units=[factors[n][0] for n in grid["variables"]],
                axes=[(np.asarray(a, float) * factors[n][1]).tolist() for n, a in zip(grid["variables"], grid["axes"])])
    scale = lambda d: {k: v * factors[k][1] if k in factors and v is not None else v for k, v in d.items()}  # noqa: E731
    return grid, [scale(p) for p in params], {k: (scale(d), f) for k, (d, f) in optima.items()}


def _inset(ax: Axes, x: np.ndarray, g: np.ndarray, px: np.ndarray, pf: np.ndarray, optima: dict, name: str) -> None:
    """Close-up of the valley: 0.4 % of the range either side of the first optimum."""
    if not optima:
        return
    x0 = next(iter(optima.values()))[0][name]
    half = 0.004 * (x[-1] - x[0])
    sel = (x >= x0 - half) & (x <= x0 + half) & np.isfinite(g)
    if sel.sum() < 3:
        return
    ins = ax.inset_axes((0.37, 0.28, 0.27, 0.3))
    ins.plot(x[sel], g[sel], ".-", color=COLOURS[0], ms=2, lw=0.8)
    near = (px >= x0 - half) & (px <= x0 + half)
    ins.plot(px[near], pf[near], ".", ms=3, color=COLOURS[2], alpha=0.7)
    for k, (design, value) in enumerate(optima.values()):
        ins.plot([design[name]], [value], MARKS[k % len(MARKS)], ms=8 - k, mfc="none", mew=1.2,
                 color=COLOURS[(k + 3) % len(COLOURS)])
    lo, hi = np.nanmin(g[sel]), np.nanmax(g[sel])
    ins.set_ylim(lo - 0.05 * (hi - lo), lo + 0.6 * (hi - lo))
    ins.set_xlim(x0 - half, x0 + half)
    ins.tick_params(labelsize=6)
    ins.text(0.03, 0.95, f"close-up, +/- {half:.2g}", transform=ins.transAxes, fontsize=7, va="top")
    ins.grid(True, alpha=0.3)


def _zoom(values: np.ndarray, f_best: float) -> tuple[float, float]:
    """y range showing the valley: from the optimum to a bit above, not the whole grid's spread."""
    values = values[np.isfinite(values)]
    hi = float(np.max(values))
    lo = float(min(np.min(values), f_best))
    return lo - 0.03 * (hi - lo), hi + 0.03 * (hi - lo)
