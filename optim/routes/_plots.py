"""Route figures as PNG bytes: map coloured by wear rate, wear rate along the route, tread life, the
duty-cycle scan; ``figures`` draws a run's at its main design."""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from optim.reporting._plots import COLOURS, figure, plt, shade_infeasible, to_png

if TYPE_CHECKING:
    from optim.results import Scan
    from optim.routes import Route
    from optim.routes._loadcases import LoadCase
    from optim.routes._sections import DutyScan, RouteEntry
    from optim.routes._stations import Stations
    from optim.study import Study


@figure
def route_map(route: Route, rate: np.ndarray, title: str) -> bytes:
    """The route in its local plane [m], each step coloured by the friction work rate [J/m], all axles."""
    from matplotlib.collections import LineCollection  # here: matplotlib costs 0.4-0.6 s to import, drawn in the figure process
    from matplotlib.colors import LogNorm

    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    assert route.x is not None and route.y is not None  # a route with positions (the caller checks)
    pts = np.column_stack([route.x, route.y])
    segs = np.stack([pts[:-1], pts[1:]], axis=1)
    values = 0.5 * (rate[:-1] + rate[1:])
    floor = max(float(values.max()) * 1e-3, 1e-9)  # log colours: three decades below the peak
    lc = LineCollection(segs, cmap="viridis", linewidths=3, capstyle="round",  # type: ignore[arg-type]  # (n, 2, 2) array of segments
                        norm=LogNorm(vmin=floor, vmax=max(float(values.max()), 2 * floor)))
    lc.set_array(np.maximum(values, floor))
    ax.add_collection(lc)
    ax.plot(*pts[0], "o", color="k", ms=6, label="start")
    ax.plot(*pts[-1], "s", color="k", ms=6, label="end")
    ax.set_aspect("equal")
    ax.autoscale()
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    fig.colorbar(lc, ax=ax, label="friction work rate, all axles [J/m] (log)")
    return to_png(fig)


@figure
def wear_rate(route: Route, rate: np.ndarray, names: Sequence[str], title: str) -> bytes:
    """Per-axle friction work rate [J/m] and the speed [km/h] against distance [m]."""
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    for i, name in enumerate(names):
        ax.plot(route.s, rate[i], color=COLOURS[i % len(COLOURS)], lw=1, label=name)
    ax.set_ylabel("friction work rate [J/m]")
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, ncol=len(names))
    ax2.plot(route.s, route.speed * 3.6, color="k", lw=1, label="speed")
    if route.limit is not None:
        ax2.plot(route.s, route.limit * 3.6, color="0.6", lw=1, ls="--", label="speed limit")
    ax2.set_xlabel("distance along the route [m]")
    ax2.set_ylabel("speed [km/h]")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=8)
    return to_png(fig)


@figure
def tread_life(entries: Sequence[RouteEntry], title: str) -> bytes:
    """Tread life [1000 km] per axle, one group of bars per route and load case; whiskers: abrasion range."""
    fig, ax = plt.subplots(figsize=(max(7.0, 1.8 * len(entries) + 3), 4.8))
    names = [a.name for a in entries[0].axles]
    width = 0.8 / len(names)
    finite = [a.tread_life_km for e in entries for a in e.axles if a.tread_life_km is not None]
    top = max(finite) / 1000 if finite else 1.0
    for i, name in enumerate(names):
        vals, lo, hi = [], [], []
        for e in entries:
            a = e.axles[i]
            v = a.tread_life_km
            vals.append(v / 1000 if v is not None else np.nan)
            rng = a.tread_life_km_range
            lo.append((v - rng[0]) / 1000 if v is not None and rng[0] is not None else 0)
            hi.append((rng[1] - v) / 1000 if v is not None and rng[1] is not None else 0)
        xs = np.arange(len(entries)) + (i - (len(names) - 1) / 2) * width
        ax.bar(xs, vals, width, color=COLOURS[i % len(COLOURS)], label=name, yerr=[lo, hi], capsize=3,
               error_kw={"elinewidth": 0.8})
    ax.set_xticks(np.arange(len(entries)))
    ax.set_xticklabels([f"{e.route}\n{e.load_case}" for e in entries], fontsize=8)
    ax.set_ylabel("tread life [1000 km]")
    ax.set_yscale("log")
    ax.set_ylim(top=top * 4)
    ax.set_title(title + "\n(bars: central abrasion coefficient; whiskers: its range)", fontsize=10)
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=len(names))
    return to_png(fig)


@figure
def duty_scan(scan: DutyScan, circle_scan: Scan | None, title: str, unit: str = "-",
              duty_opt: tuple[float, float] | None = None, circle_opt: tuple[float, float] | None = None) -> bytes:
    """The duty-cycle objective and the circle's along the one design variable, each relative to its
    reported optimum (``duty_opt``, ``circle_opt``: (x, objective) of IPOPT's constrained optima, starred);
    grid points outside the study's constraints are shaded and drawn dashed, so a curve may dip below 1
    only where no design is allowed."""

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    curves: list[tuple[DutyScan | Scan, tuple[float, float] | None, str, str]] = [
        (scan, duty_opt, COLOURS[0], "duty cycle (routes x load cases)")]
    if circle_scan is not None and circle_scan.variable == scan.variable:
        curves.append((circle_scan, circle_opt, COLOURS[1], "circle (the core maneuver)"))
    shaded, allowed_ratios, beyond_ratios = False, [1.0], [1.0]
    for s, opt, colour, label in curves:
        grid, values = np.asarray(s.grid, float), np.asarray(s.objective, float)
        ok = np.asarray(s.feasible or [True] * len(grid), bool)
        ref = opt[1] if opt is not None else (values[ok].min() if ok.any() else values.min())
        allowed_ratios += list(values[ok] / ref)
        beyond_ratios += list(values[~ok] / ref)
        ax.plot(grid, np.where(ok, values / ref, np.nan), color=colour, label=label)
        if not ok.all():
            ax.plot(grid, np.where(ok, np.nan, values / ref), "--", color=colour, alpha=0.5, lw=1)
            if not shaded:
                shade_infeasible(ax, grid, ok, label="outside the constraints (handling, steering lock at the stations)" if s is scan
                                 else "outside the study's constraints")
                shaded = True
        if opt is not None:
            ax.plot([opt[0]], [1.0], "*", ms=11, color=colour, label=f"its optimum (IPOPT, within the constraints): {opt[0]:.4g}")
    # the scale follows the designs the constraints allow: outside them a curve may rise by orders of magnitude
    # (stations near losing their steady state), which would flatten every allowed design onto one line
    allowed, beyond = (np.asarray(r)[np.isfinite(r)] for r in (allowed_ratios, beyond_ratios))
    top = 1.0 + 1.25 * (allowed.max() - 1.0) if allowed.max() > 1.0 else 1.1
    top = max(top, 1.1)
    if beyond.max() > 2.0 * top:
        low = min(allowed.min(), beyond.min())
        ax.set_ylim(low - 0.05 * (top - low), top)
        ax.annotate(f"dashed, outside the constraints: up to {beyond.max():.3g} x, off the scale", (0.01, 0.97),
                    xycoords="axes fraction", va="top", fontsize=8, color="0.3")
    ax.set_xlabel(f"{scan.variable} [{unit}]")
    ax.set_ylabel("objective / its optimum's [-]")
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return to_png(fig)


def figures(stations: Stations, x: Sequence[float] | np.ndarray, routes: Sequence[Route], cases: Sequence[LoadCase],
            study: Study, entries: Sequence[RouteEntry], design: str) -> dict[str, bytes]:
    """The run's figures at its main design ``design`` (x): per route its map (where positions are known) and
    its wear rate along the way, of the first load case; the tread life of every route and load case."""
    lc = cases[0]
    figs = {}
    for r in routes:
        st = stations.at(x, r, lc)
        rate = st["lateral_work"] + st["longitudinal_work"]  # J/m per axle
        names = lc.vehicle.axle_names
        if r.x is not None:
            plan = " - plan view integrated from the segments' curvature" if r.source == "segments" else ""
            figs[f"route_{r.name}_map.png"] = route_map(r, rate.sum(axis=0), f"{study.name}: {r.name}, {lc.name} ({design}){plan}")
        figs[f"route_{r.name}_wear_rate.png"] = wear_rate(r, rate, names, f"{study.name}: {r.name}, {lc.name} ({design})")
    figs["route_tread_life.png"] = tread_life(entries, f"{study.name}: tread life per axle ({design})")
    return figs
