"""A route study's answer is the duty cycle's: its report leads with it, and the compare index shows it.

Reference: a duty-cycle section written by hand (the layout of results.json's ``route_duty_cycle``).
"""
from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

from optim.compare import route_table
from optim.stages.route import duty_lead as lead

DUTY = {
    "measure": "max_axle",
    "routes": [{"name": "line_788"}, {"name": "across"}],
    "load_cases": [{"name": "full"}, {"name": "off_peak"}],
    "designs": {"baseline": {"steer[front2]": 0.6937}, "duty_optimum": {"steer[front2]": 0.8703},
                "tread_life_optimum": {"steer[front2]": 0.7635}, "circle_optimum": {"steer[front2]": 1.0}},
    "objective": {"baseline": 155.61, "duty_optimum": 133.33, "tread_life_optimum": 146.22, "circle_optimum": 247.32},
    "duty_cycle_life": {"baseline": {"first_worn_axle": "rear2", "first_worn_km": 31319.0},
                        "duty_optimum": {"first_worn_axle": "front2", "first_worn_km": 16091.0},
                        "tread_life_optimum": {"first_worn_axle": "rear2", "first_worn_km": 33096.0},
                        "circle_optimum": {"first_worn_axle": "front2", "first_worn_km": 8784.0}},
}


def test_the_report_leads_with_the_duty_cycle():
    text = lead(DUTY, None)
    assert text.startswith("**Over the duty cycle** (line_788, across; load cases full, off_peak) the least worst-axle "
                           "wear is at **steer[front2] = 0.8703** (original 0.6937): 155.61 -> 133.33 J/m (-14.32 %).")
    assert "first tyres to replace are front2's, after 16,091 km (at the baseline: rear2's, after 31,319 km)" in text
    assert "steer[front2] = 0.7635, replaces them after 33,096 km" in text
    assert text.endswith(f"over the duty cycle it wears {100 * (247.32 / 133.33 - 1):.2f} % more.")
    assert lead({**DUTY, "designs": {"baseline": {"steer[front2]": 0.6937}}}, None) == ""  # nothing optimised


def test_the_compare_index_shows_route_results():
    runs = [SimpleNamespace(results={"route_duty_cycle": DUTY}, folder=Path("bus")),
            SimpleNamespace(results={"study": "circle"}, folder=Path("circle"))]  # no route: no row
    html = route_table(runs, ["bus", "circle"])
    assert html.count("<tr>") == 2  # the header and the one route study
    for cell in ("line_788, across", "steer[front2] = <b>0.8703</b>", "155.61", "133.33", "-14.32 %",
                 "rear2 after 31,319 km", "front2 after 16,091 km", "rear2 after 33,096 km",
                 f"{100 * (247.32 / 133.33 - 1):+.2f} %"):
        assert cell in html, cell
    assert route_table(runs[1:], ["circle"]) == ""
