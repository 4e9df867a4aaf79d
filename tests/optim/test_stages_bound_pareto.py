"""The ``bound`` and ``pareto`` study blocks end to end: CLI, results.json, report, input errors. The run's
figures are placeholders (tests/optim/placeholder_figures.py): what the two figures show is checked on the main
study's (tests/optim/reporting/test_figures.py)."""
import json

import pytest

from optim import run
from optim.cli import run_main
from tests.optim.placeholder_figures import PNG, placeholder_figures

STUDY = """\
study: s
vehicle:
  preset: heavy_passenger_vehicle
maneuver:
  kind: {kind}
  radius: 100.0
  steer_deg: 1.0
  speeds_kmh: [20, 50, 80]
{design}objective:
  measure: max_axle
{blocks}
"""
DESIGN = """\
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
"""


def write(tmp_path, kind="fixed_path", design=DESIGN, blocks="bound: {}\npareto: {handling: understeer_gradient_change, trials: 60}"):
    path = tmp_path / "study.yaml"
    path.write_text(STUDY.format(kind=kind, design=design, blocks=blocks))
    return path


def test_bound_and_pareto_sections(tmp_path):
    out = tmp_path / "out"
    with placeholder_figures():
        assert run_main([str(write(tmp_path)), "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    b = res["bound"]
    assert b["status"] == "optimal" and b["steerable"] == ["front1", "front2"]
    assert b["bound"] <= res["optimum"]["objective"] * (1 + 1e-9)
    assert b["bound"] <= res["baseline"]["objective"]
    assert b["gap"] == pytest.approx(res["optimum"]["objective"] - b["bound"], rel=1e-12)
    assert b["gap_percent"] == pytest.approx(100 * b["gap"] / b["bound"], rel=1e-12)
    assert b["relation_optimum"]["front2"] == pytest.approx(res["optimum"]["design"]["steer[front2]"], rel=1e-12)
    assert len(b["solution"]["steer_ratio"]["front2"]) == 3
    p = res["pareto"]
    assert p["n_trials"] == 60
    assert p["baseline"]["wear"] == pytest.approx(res["baseline"]["objective"], rel=1e-12)
    assert p["baseline"]["handling_change_percent"] == pytest.approx(0.0, abs=1e-9)
    feasible = [(t["wear"], t["handling_change_percent"]) for t in p["trials"] if t.get("feasible")]
    for f in p["front"]:
        v = (f["wear"], f["handling_change_percent"])
        assert not any(o[0] <= v[0] and o[1] <= v[1] and o != v for o in feasible)
    # each front design's per-axle wear: its max is the max_axle objective; the baseline's equals the core's
    for f in p["front"]:
        assert max(f["axle_wear"]) == pytest.approx(f["wear"], rel=1e-9)
    base = [f for f in p["front"] if f["handling_change_percent"] == 0.0 and f["number"] == 0]
    assert base and base[0]["axle_wear"] == pytest.approx(res["baseline"]["axle_wear"], rel=1e-9)
    # the enqueued optimum is on the front or dominated by it
    assert min(f["wear"] for f in p["front"]) <= res["optimum"]["objective"] * (1 + 1e-12)
    report = (out / "report.md").read_text()
    assert "## Convex lower bound" in report and "## Wear against handling" in report
    for name in ("bound_steer_relation.png", "pareto_front.png"):  # the stages' figures, linked and written
        assert f"]({name})" in report and (out / name).read_bytes() == PNG


def test_pareto_seed_repeats(tmp_path):
    path = write(tmp_path, blocks="pareto: {handling: yaw_rate_gain_change, speed_kmh: 60, trials: 40, sampler: motpe}")
    fronts = []
    for k in range(2):
        out = run(path, tmp_path / f"o{k}", options={"seed": 11, "figures": False}).out
        fronts.append(json.loads((out / "results.json").read_text())["pareto"]["front"])
    assert fronts[0] == fronts[1]
    # without a CLI seed the block's seed (default 1) holds, and another seed gives another search
    a = json.loads(run(path, tmp_path / "a", options={"figures": False}).results_json.read_text())["pareto"]
    b = json.loads(run(path, tmp_path / "b", options={"figures": False}).results_json.read_text())["pareto"]
    assert a["seed"] == 1 and a["front"] == b["front"] and a["front"] != fronts[0]


@pytest.mark.parametrize("kind,design,blocks,needle", [
    ("step_steer", DESIGN, "bound: {}", "bound: the convex bound needs maneuver.kind fixed_path"),
    ("fixed_path", DESIGN, "bound: {steerable: [front1]}", "bound.steerable: must include every steered axle"),
    ("fixed_path", DESIGN, "bound: {steerable: [front1, front2, rear9]}", "bound.steerable[2]: no axle 'rear9'"),
    ("fixed_path", DESIGN, "bound: {steerable: []}", "bound.steerable"),
    ("fixed_path", DESIGN, "bound: {steer: [front1]}", "unknown key 'steer'"),
    ("fixed_path", DESIGN, "pareto: {handling: yaw_rate_gain_change}", "yaw_rate_gain_change needs speed_kmh"),
    ("fixed_path", DESIGN, "pareto: {handling: understeer_gradient_change, speed_kmh: 50}", "speed_kmh is only for"),
    ("fixed_path", DESIGN, "pareto: {handling: understeer_gradient_change, sampler: cmaes}", "pareto.sampler"),
    ("fixed_path", "", "pareto: {handling: understeer_gradient_change}", "pareto: the multi-objective search needs a design block"),
])
def test_bad_blocks_are_one_line_errors(tmp_path, capsys, kind, design, blocks, needle):
    out = tmp_path / "out"
    assert run_main([str(write(tmp_path, kind, design, blocks)), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert needle in err
    assert "Traceback" not in err
    assert not out.exists()
