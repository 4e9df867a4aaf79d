"""The comparison's rows (``optim.core._optimize.compare_section``) evaluate wear and handling once per maneuver
kind (its objectives and their spreads from one function of the kind's graph): every number of every row equals,
bit for bit, the row's own problem evaluating its designs."""
from pathlib import Path

import numpy as np
import pytest
import yaml

from optim import Caches
from optim.core._evaluate import evaluate_design
from optim.core._optimize import compare_section, objective_spread
from optim.pipeline import load_study
from optim.problem import problem_of

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", ["heavy_passenger_vehicle", "light_commercial_vehicle"])
def test_each_row_is_its_own_problems_evaluation(name, tmp_path):
    # the shipped study at its first, middle and last speed: the rows and their evaluation per kind are the
    # same at any number of speeds, and bit-for-bit equality does not depend on it
    spec = yaml.safe_load((ROOT / "studies" / f"{name}.yaml").read_text())
    speeds = spec["maneuver"]["speeds_kmh"]
    spec["maneuver"]["speeds_kmh"] = [speeds[0], speeds[len(speeds) // 2], speeds[-1]]
    (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(spec))
    study = load_study(tmp_path / f"{name}.yaml")
    caches = Caches()
    rows = compare_section(study, caches=caches)
    assert len({row.kind for row in rows}) == len(study.compare.kinds) and len(rows) > len(study.compare.kinds)
    for row in rows:
        problem = problem_of(study, kind=row.kind, measure=row.measure, caches=caches)
        x = np.array([row.design[v.label] for v in problem.variables])
        base = evaluate_design(problem, problem.baseline, friction=False)
        opt = evaluate_design(problem, x, friction=False)
        assert row.objective_baseline == base["objective"] and row.objective == opt["objective"]
        assert row.axle_wear_baseline == base["axle_wear"] and row.axle_wear == opt["axle_wear"]
        assert row.understeer_gradient_baseline == base["handling"]["understeer_gradient"]
        assert row.understeer_gradient == opt["handling"]["understeer_gradient"]
        assert row.objective_change_percent == 100.0 * (opt["objective"] - base["objective"]) / base["objective"]
        assert row.objective_spread == objective_spread(problem) or np.isnan(row.objective_spread) and np.isnan(objective_spread(problem))


def test_a_row_is_the_same_in_a_comparison_of_one_measure(tmp_path):
    # each kind's objectives are one function's outputs: with one measure it has one output, and the row is the same
    spec = yaml.safe_load((ROOT / "studies" / "heavy_passenger_vehicle.yaml").read_text())
    speeds = spec["maneuver"]["speeds_kmh"]
    spec["maneuver"]["speeds_kmh"] = [speeds[0], speeds[-1]]
    measures = spec["compare"]["measures"]
    assert len(measures) > 1
    rows = {}
    for chosen in (measures, measures[-1:]):
        spec["compare"]["measures"] = chosen
        (tmp_path / "study.yaml").write_text(yaml.safe_dump(spec))
        rows[len(chosen)] = compare_section(load_study(tmp_path / "study.yaml"), caches=Caches())
    alone = rows[1]
    assert [r.measure for r in alone] == measures[-1:] * len(spec["compare"]["kinds"])
    for row in alone:
        among = next(r for r in rows[len(measures)] if (r.kind, r.measure) == (row.kind, row.measure))
        assert row == among
