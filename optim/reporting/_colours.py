"""One colour per axle (and per curve), the same in report.md's PNGs and report.html's figures.

matplotlib's default colour cycle ("tab10"), here so that no module imports matplotlib for it: axle
``i`` is ``COLOURS[i % len(COLOURS)]`` everywhere.
"""
from __future__ import annotations

COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")


def axle_colour(i: int) -> str:
    """The colour of axle ``i`` (0 = the front one)."""
    return COLOURS[i % len(COLOURS)]
