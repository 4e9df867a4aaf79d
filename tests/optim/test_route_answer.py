"""A route study's answer is the duty cycle's: its report leads with it, and the compare index shows it.

Reference: a duty-cycle section written by hand (the layout of results.json's ``route_duty_cycle``).
"""
from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

from optim.compare import route_table
from optim.routes._report import lead
from optim.routes._sections import RouteDutyCycle
from optim.routes._spec import AbrasionSpec


def _life(first, km, other_km):
    """One design's duty-cycle life of two axles, ``first`` worn first after ``km`` (the other after ``other_km``)."""
    kms = [km, other_km] if first == "front2" else [other_km, km]
    return {"first_worn_axle": first, "first_worn_km": km, "axles": ["front2", "rear2"],
            "friction_work_per_km": [1500.0, 2500.0], "tread_life_km": kms,
            "tread_life_km_range": [[0.2 * v, 1.3 * v] for v in kms]}


DUTY = {
    "measure": "max_axle",
    "routes": [{"name": "line_788"}, {"name": "across"}],
    "load_cases": [{"name": "full"}, {"name": "off_peak"}],
    "designs": {"baseline": {"steer[front2]": 0.6937}, "duty_optimum": {"steer[front2]": 0.8703},
                "tread_life_optimum": {"steer[front2]": 0.7635}, "circle_optimum": {"steer[front2]": 1.0}},
    "objective": {"baseline": 155.61, "duty_optimum": 133.33, "tread_life_optimum": 146.22, "circle_optimum": 247.32},
    "duty_cycle_life": {"baseline": _life("rear2", 31319.0, 90000.0), "duty_optimum": _life("front2", 16091.0, 40000.0),
                        "tread_life_optimum": _life("rear2", 33096.0, 35000.0),
                        "circle_optimum": _life("front2", 8784.0, 60000.0)},
    "tyres": {"tread_depth": [0.012, 0.012], "tread_width": [0.3, 0.3], "diameter": [1.0, 1.0], "density": 1150.0,
              "count": [2, 4]},
}


def typed(duty: dict) -> RouteDutyCycle:
    """The hand-written section as the stage types it, the fields the lead does not read filled in."""
    return RouteDutyCycle.from_dict({
        "aggregate": "expected", "solver": None, "tread_life_solver": None, "first_worn": {},
        "abrasion_mg_per_kJ": {"driving": None, "coefficient_mg_per_kJ": 2.4, "low_mg_per_kJ": 1.8, "high_mg_per_kJ": 11.2,
                               "source": "by hand"},
        **duty,
        "routes": [{"name": r["name"], "share": 0.5, "source": "segments", "distance": 1000.0, "stations": 10,
                    "has_map": False, "info": {}} for r in duty["routes"]],
        "load_cases": [{"name": c["name"], "share": 0.5, "mass": 26000.0, "yaw_inertia": 3e5, "loads": [1e5, 1e5],
                        "note": ""} for c in duty["load_cases"]],
        "tyres": {**duty["tyres"], "tread_width_from": ["study"] * 2, "diameter_from": ["study"] * 2, "axles": ["front2", "rear2"]},
    })


STUDY = SimpleNamespace(block=lambda key: SimpleNamespace(abrasion=AbrasionSpec()), vehicle=SimpleNamespace(mass=26000.0))


def test_the_report_leads_with_tread_life_and_then_the_duty_cycle():
    text = lead(typed(DUTY), STUDY)
    assert text.startswith("## Tread life\n\n**First tyres to replace** - duty optimum: **front2's tyres after 16,091 km**")
    assert "baseline: **rear2's tyres after 31,319 km**" in text  # the same tyres and distances as the answer below
    answer = text.split("\n\n")[-1]
    assert answer.startswith("**Over the duty cycle** (line_788, across; load cases full, off_peak) the least worst-axle "
                             "wear is at **steer[front2] = 0.8703** (original 0.6937): 155.61 -> 133.33 J/m (-14.32 %).")
    assert "first tyres to replace are front2's, after 16,091 km (at the baseline: rear2's, after 31,319 km)" in answer
    assert "steer[front2] = 0.7635, replaces them after 33,096 km" in answer
    assert answer.endswith(f"over the duty cycle it wears {100 * (247.32 / 133.33 - 1):.2f} % more.")
    alone = lead(typed({**DUTY, "designs": {"baseline": {"steer[front2]": 0.6937}}}), STUDY)  # nothing optimised: no answer
    assert "**Over the duty cycle**" not in alone and alone.startswith("## Tread life")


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
