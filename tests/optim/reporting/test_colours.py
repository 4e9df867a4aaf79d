"""An axle has one colour in report.md's PNGs and in report.html's figures (``optim.reporting._colours``)."""
from __future__ import annotations

import json

from optim import load_study, solve
from optim.reporting import _colours as colours
from optim.reporting import _figures as figures
from optim.reporting import _plots as plots
from optim.web import _figures as web


def test_one_colour_order_for_both_reports():
    assert figures.COLOURS is plots.COLOURS is web.COLOURS is colours.COLOURS
    assert colours.COLOURS[:4] == ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728")  # matplotlib's tab10
    assert [colours.axle_colour(i) for i in (0, 10, 11)] == [colours.COLOURS[0], colours.COLOURS[0], colours.COLOURS[1]]


def test_the_web_figure_colours_each_axle_as_the_png_does():
    study = {"study": "s", "vehicle": {"preset": "heavy_passenger_vehicle"},
             "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [20, 60]}}
    res = json.loads(json.dumps(solve(load_study(study)).to_dict()))  # the baseline only, as results.json holds it
    (fig,) = web.wear_vs_speed(res)
    names = [a["name"] for a in res["vehicle"]["axles"]]
    assert len(fig["data"]) == len(names) == 4
    for trace in fig["data"]:
        axle = names.index(trace["name"].split(",")[0])
        assert trace["line"]["color"] == colours.axle_colour(axle)
