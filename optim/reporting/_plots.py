"""Figures of a study as PNG bytes (matplotlib, Agg). Units on every axis."""
from __future__ import annotations

import io
import textwrap
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from optim.reporting._figures import COLOURS, DPI, figure, plt  # noqa: F401  (plt: matplotlib.pyplot, imported on first use)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.layout_engine import TightLayoutEngine


def to_png(fig: Figure, layout: bool = True, rect: tuple[float, float, float, float] | None = None) -> bytes:
    """PNG bytes of ``fig``, drawn once: laid out tight (within ``rect`` of the figure, e.g. to leave room for a
    figure legend below), unless ``layout`` is False (the caller laid it out). A title or axis label longer
    than its room (its axes; the canvas, for the suptitle) is wrapped and the layout made again: no title
    or label runs off the image or over the next panel's."""
    if layout:
        # fig.tight_layout()'s layout, applied once: it leaves a placeholder layout engine behind, for
        # which savefig lays every text out again in a dry draw before the real one
        from matplotlib.layout_engine import TightLayoutEngine

        # rect=None as fig.tight_layout() passes it: one layout pass (a rect, even (0, 0, 1, 1), makes a second);
        # matplotlib's stubs allow only a tuple, the engine takes None
        engine = TightLayoutEngine(rect=rect)  # type: ignore[arg-type]
        lay_out(fig, engine)
        if wrap_wide_titles(fig):
            lay_out(fig, engine)
        keep_titles_placed(fig)
    fig.canvas.draw()
    png = encode_png(np.asarray(fig.canvas.buffer_rgba()))  # type: ignore[attr-defined]  # Agg's canvas
    plt.close(fig)
    return png


def lay_out(fig: Figure, engine: TightLayoutEngine) -> None:
    """``engine.execute(fig)``, each axes measured once. Within a rect the tight layout makes two passes, the second
    from the first's margins, and each measures every axes with all it draws; nothing moves between them (the
    layout is applied after both), so the second pass reads the first's measures: the same layout, at half its cost."""
    measured: dict = {}
    for ax in fig.axes:
        def tight(*args: object, _ax: Axes = ax, _own: Callable = ax.get_tightbbox, **kwargs: object) -> object:
            key = (_ax, args, tuple(sorted(kwargs.items())))
            if key not in measured:
                measured[key] = _own(*args, **kwargs)
            return measured[key]
        setattr(ax, "get_tightbbox", tight)  # noqa: B010 - this layout's only (mypy: not the method's signature)
    try:
        engine.execute(fig)
    finally:
        for ax in fig.axes:
            del ax.get_tightbbox  # the class's own again: the draw and any later layout measure afresh


PNG_COMPRESSION = 3  # zlib level: a third less CPU than the default 6, and the files no larger (RGB, no alpha)


def encode_png(rgba: np.ndarray) -> bytes:
    """PNG bytes of an RGBA image (height x width x 4, uint8) at ``DPI``: RGB when it is opaque (a figure on its
    own background always is), the same pixels in three quarters of the data; the same bytes for the same pixels."""
    from PIL import Image  # start-up time: loads with matplotlib, in the figure process only

    opaque = bool((rgba[..., 3] == 255).all())
    image = Image.fromarray(np.ascontiguousarray(rgba[..., :3]) if opaque else np.ascontiguousarray(rgba))
    buf = io.BytesIO()
    image.save(buf, format="png", compress_level=PNG_COMPRESSION, dpi=(DPI, DPI))
    return buf.getvalue()


def keep_titles_placed(fig: Figure) -> None:
    """Leave each axes' titles where the layout put them, where nothing can rise above the axes' top edge (x
    ticks and label below, no y offset text, no twin or child axes): matplotlib would otherwise place them again
    in the draw, measuring the whole y axis once more for each (a tenth of a figure's drawing), to land on the
    same spot. Titles of any other axes are placed as before."""
    for ax in fig.axes:
        if getattr(ax, "_autotitlepos", False) is False:  # matplotlib 3.x: None or True = placed at each draw
            continue
        titles = [t for t in (ax.title, getattr(ax, "_left_title", None), getattr(ax, "_right_title", None)) if t is not None]
        offset = ax.yaxis.offsetText
        # what matplotlib 3.x looks at above the axes (private: another version without them keeps its own placement)
        twins, aligned = getattr(ax, "_twinned_axes", None), getattr(fig, "_align_label_groups", {}).get("title")
        alone = (not ax.child_axes and twins is not None and twins.get_siblings(ax) == [ax]
                 and aligned is not None and aligned.get_siblings(ax) == [ax])
        if (alone and ax.xaxis.get_ticks_position() not in ("top", "unknown") and ax.xaxis.get_label_position() != "top"
                and not (offset.get_visible() and offset.get_text()) and all(t.get_position()[1] == 1.0 for t in titles)):
            setattr(ax, "_autotitlepos", False)  # noqa: B010 - a private attribute, not in matplotlib's stubs


def wrap_wide_titles(fig: Figure) -> bool:
    """Wrap each title and axis label longer than its room onto as many lines as it needs, at spaces: an axes
    title and x label within the axes' width, a y label within their height (so none runs over the next
    panel's or off the image), the figure's suptitle within the canvas less the layout's padding. True if any
    was wrapped (the layout is then stale)."""
    import matplotlib  # start-up time: matplotlib loads only when used (python -X importtime)

    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]  # Agg's canvas (the engine's only backend)
    pad = 1.08 * matplotlib.rcParams["font.size"] * fig.dpi / 72  # tight layout's padding (1.08 font sizes) in pixels
    box = fig.bbox
    lo, hi = box.x0 + pad, box.x1 - pad
    texts = [(getattr(fig, "_suptitle", None), 0, lo, hi)]  # matplotlib 3.x's private title artists
    for ax in fig.axes:
        across = (max(lo, ax.bbox.x0), min(hi, ax.bbox.x1))
        texts += [(t, 0, *across) for t in (ax.title, getattr(ax, "_left_title", None),
                                                  getattr(ax, "_right_title", None), ax.xaxis.label)]
        texts.append((ax.yaxis.label, 1, max(box.y0 + pad, ax.bbox.y0), min(box.y1 - pad, ax.bbox.y1)))
    wrapped = False
    for text, vertical, start, end in texts:
        if text is None or not text.get_visible() or not text.get_text():
            continue
        original = text.get_text().split("\n")
        chars = max(map(len, original))
        for _ in range(8):  # a proportional font: narrow it until it fits (a word longer than the room stays whole)
            bb = text.get_window_extent(renderer)
            a, b = (bb.y0, bb.y1) if vertical else (bb.x0, bb.x1)
            if a >= start - 0.5 and b <= end + 0.5:
                break
            align = "center" if vertical else text.get_horizontalalignment()
            room = {"left": end - a, "right": b - start}.get(align, end - start)
            chars = min(chars - 1, int(chars * room / (b - a)))
            if chars < 8:
                break
            text.set_text("\n".join(textwrap.fill(line, chars, break_long_words=False, break_on_hyphens=False)
                                     for line in original))
            wrapped = True
    return wrapped


DISPLAY_UNITS = {"N/rad": ("kN/rad", 1e-3)}  # SI unit -> (unit on a plot axis, factor): stiffnesses in kN/rad
MIN_SPAN = 1.0  # per cent: a change panel spans at least +/- this, so round-off is never drawn at full scale


def display_unit(unit: str) -> tuple[str, float]:
    """(unit shown on an axis, factor from SI): the numbers a reader knows, e.g. kN/rad for a stiffness."""
    return DISPLAY_UNITS.get(unit, (unit, 1.0))


def at_least(ax: Axes, values: ArrayLike, span: float = MIN_SPAN) -> None:
    """Keep the y axis at least +/- ``span`` around 0 (a change of 1e-14 % is no change, not a full-scale curve)."""
    values = np.asarray(values, float)
    finite = values[np.isfinite(values)]
    lo, hi = (min(finite.min(), 0.0), max(finite.max(), 0.0)) if finite.size else (0.0, 0.0)
    if hi - lo < 2 * span:
        mid = (hi + lo) / 2
        ax.set_ylim(mid - span, mid + span)


@figure
def wear_vs_speed(speeds_kmh: Sequence[float], axle_names: Sequence[str], curves: dict, title: str, weights: Sequence[float] | None = None,
                  objective: str | None = None) -> bytes:
    """Per-axle wear index [N m] against speed (absolute, log scale); ``curves``: label -> n_speeds x n_axles.

    With two curves (baseline, optimum) a second panel shows each axle's change at each speed as a
    share of the baseline objective, 100 w_k (W_new - W_base) / f_base [%] (``weights``: the speed
    weights w_k, ``objective``: f_base): a large relative change of a negligible wear stays small.
    """
    labels = list(curves)
    compare = len(labels) == 2
    fig, axes = plt.subplots(1, 2 if compare else 1, figsize=(12, 4.6) if compare else (7.5, 4.6), squeeze=False)
    ax = axes[0, 0]
    styles = ["--", "-", ":", "-."]
    for k, (label, wear) in enumerate(curves.items()):
        wear = np.asarray(wear)
        for i, name in enumerate(axle_names):
            ax.plot(speeds_kmh, wear[:, i], styles[k % len(styles)], color=COLOURS[i % len(COLOURS)],
                    marker="o", ms=3, label=f"{name} ({label})")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("wear index W = Ab C alpha^2 S F_N/F_N0 [N m]")
    ax.set_yscale("log")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    if compare:
        base, new = (np.asarray(curves[k]) for k in labels)
        ax2 = axes[0, 1]
        w = np.ones(base.shape[0]) if weights is None else np.asarray(weights, float)
        scale = float(objective) if objective else float((w @ base).sum())
        change = 100.0 * w[:, None] * (new - base) / scale
        for i, name in enumerate(axle_names):
            ax2.plot(speeds_kmh, change[:, i], "-", color=COLOURS[i % len(COLOURS)], marker="o", ms=3, label=name)
        ax2.axhline(0.0, color="k", lw=0.8)
        at_least(ax2, change)
        ax2.set_xlabel("speed [km/h]")
        share = "baseline objective" if objective else "baseline total wear"
        ax2.set_ylabel(f"weighted wear change [% of {share}]")
        ax2.set_title(f"{labels[1]} - {labels[0]} per axle and speed\n(x speed weight / objective)")  # two lines: one is wider than the panel
        ax2.grid(True, alpha=0.3)
        ax2.legend(fontsize=8)
    return to_png(fig)


def shade_infeasible(ax: Axes, x: ArrayLike, feasible: ArrayLike, label: str = "outside the study's constraints") -> None:
    """Grey bands over the runs of grid points that break a constraint (or have no steady state)."""
    x, bad = np.asarray(x, float), ~np.asarray(feasible, bool)
    if not bad.any():
        return
    step = (x[-1] - x[0]) / max(len(x) - 1, 1) / 2
    edges = np.flatnonzero(np.diff(np.concatenate([[0], bad.astype(int), [0]])))
    for k, (a, b) in enumerate(zip(edges[::2], edges[1::2] - 1)):
        ax.axvspan(x[a] - step, x[b] + step, color="0.85", zorder=0, label=label if k == 0 else None)


def _with_unit(value: float, shown: str) -> str:
    return f"{value:.4g}" if shown in ("-", "") else f"{value:.4g} {shown}"


@figure
def objective_scan(label: str, unit: str, grid: ArrayLike, values: ArrayLike, marks: dict, title: str, feasible: ArrayLike | None = None,
                   ylabel: str = "objective [N m]") -> bytes:
    """Objective [N m] along one design variable, with marked designs (label -> (x, f)); grid points outside
    the study's constraints shaded and drawn dashed, so a constrained optimum above the curve's minimum is
    explained by the band it avoids."""
    shown, factor = display_unit(unit)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    x, v = np.asarray(grid, float) * factor, np.asarray(values, float)
    ok = np.ones(len(x), bool) if feasible is None else np.asarray(feasible, bool)
    ax.plot(x, np.where(ok, v, np.nan), "-", color=COLOURS[0], label="objective, the others at the optimum")
    if not ok.all():
        ax.plot(x, np.where(ok, np.nan, v), "--", color=COLOURS[0], alpha=0.5, lw=1)
        shade_infeasible(ax, x, ok)
    for k, (name, (xm, f)) in enumerate(marks.items()):
        ax.plot([xm * factor], [f], "o*sD"[k % 4], ms=9, color=COLOURS[(k + 1) % len(COLOURS)],
                label=f"{name}: {_with_unit(xm * factor, shown)}")
    ax.set_xlabel(f"{label} [{shown}]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return to_png(fig)


@figure
def roll_load_transfer(speeds_kmh: Sequence[float], axle_names: Sequence[str], curves: dict, srt_g: float, title: str,
                       stations: bool = False) -> bytes:
    """Each axle's lateral load transfer [kN] against speed; ``curves``: label -> n_speeds x n_axles [N].

    ``stations``: the speeds are a route's equivalent stations, each of its own curvature, not a speed sweep:
    points only, no line between them (one would read as the transfer between two speeds on one bend)."""
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    styles = ["--", "-"]
    for k, (label, transfer) in enumerate(curves.items()):
        transfer = np.asarray(transfer) / 1e3
        for i, name in enumerate(axle_names):
            ax.plot(speeds_kmh, transfer[:, i], ls="none" if stations else styles[k % len(styles)],
                    color=COLOURS[i % len(COLOURS)], marker="os"[k % 2] if stations else "o",
                    ms=5 - 2 * (k % 2) if stations else 3, label=f"{name} ({label})")
    ax.set_xlabel("speed [km/h]" + (" of the route's equivalent station" if stations else ""))
    ax.set_ylabel("load transfer, inner to outer [kN]")
    ax.set_title(f"{title} (SRT {srt_g:.3f} g)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    return to_png(fig)
