"""An axle has one colour in report.md's PNGs and in report.html's figures (``optim._colours``)."""
from __future__ import annotations

from optim import _colours as colours
from optim import _figures as figures
from optim import _plots as plots
from optim.web import _figures as web


def test_one_colour_order_for_both_reports():
    assert figures.COLOURS is plots.COLOURS is web.COLOURS is colours.COLOURS
    assert colours.COLOURS[:4] == ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728")  # matplotlib's tab10
    assert [colours.axle_colour(i) for i in (0, 10, 11)] == [colours.COLOURS[0], colours.COLOURS[0], colours.COLOURS[1]]


def test_the_web_figure_colours_each_axle_as_the_png_does():
    res = {"study": "s", "vehicle": {"axles": [{"name": n} for n in ("front1", "front2", "rear1")]},
           "maneuver": {"speeds": [10.0, 20.0], "kind": "fixed_path"},
           "baseline": {"wear": [[1.0, 2.0, 3.0], [2.0, 3.0, 4.0]]}, "optimum": {"wear": [[1.0, 2.0, 3.0], [2.0, 3.0, 4.0]]}}
    (fig,) = web.wear_vs_speed(res)
    for trace in fig.data:
        axle = ["front1", "front2", "rear1"].index(trace.name.split(",")[0])
        assert trace.line.color == colours.axle_colour(axle)
