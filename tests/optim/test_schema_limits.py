"""Finite, physical numbers and bounded counts: each absurd input the issue found is one exit-2 line naming its key."""
import re
import sys
from pathlib import Path

import pytest

from optim import StudyError
from optim.pipeline import load_study
from optim.schema import MAX, RANGES

ROOT = Path(__file__).resolve().parents[2]
CUSTOM = """\
study: s
vehicle:
  mass: 1500.0
  yaw_inertia: 2500.0
  axles:
    - {name: front, x: 1.2, cornering_stiffness: 120000.0, steer: 1.0}
    - {name: rear, x: -1.4, cornering_stiffness: 110000.0}
maneuver: {kind: step_steer, steer_deg: 1.0, speeds_kmh: [20, 40, 60], distance: 1.0, abrasion: 1.0}
design:
  variables:
    - {name: wheelbase_scale, bounds: [0.9, 1.1]}
objective: {measure: total, speed_weights: [1, 1, 1]}
"""
SWEEP = (ROOT / "studies" / "heavy_passenger_vehicle_sweep.yaml").read_text()
SEARCH = (ROOT / "studies" / "heavy_passenger_vehicle_search.yaml").read_text()
MAIN = (ROOT / "studies" / "heavy_passenger_vehicle.yaml").read_text()


def messages(tmp_path, text):
    p = tmp_path / "s.yaml"
    p.write_text(text)
    with pytest.raises(StudyError) as exc:
        load_study(p)
    return exc.value.messages


CASES = [
    (CUSTOM.replace("mass: 1500.0", "mass: 1e308"), "vehicle.mass", "physical range [1, 1e+06] kg"),
    (CUSTOM.replace("mass: 1500.0", "mass: 0.5"), "vehicle.mass", "physical range"),
    (CUSTOM.replace("yaw_inertia: 2500.0", "yaw_inertia: 1e-320"), "vehicle.yaw_inertia", "subnormal"),
    (CUSTOM.replace("steer: 1.0}", "steer: 1e-320}"), "vehicle.axles[0].steer", "subnormal"),
    (CUSTOM.replace("cornering_stiffness: 120000.0", "cornering_stiffness: 1e308"), "vehicle.axles[0].cornering_stiffness", "N/rad"),
    (CUSTOM.replace("steer_deg: 1.0", "steer_deg: 1e308"), "maneuver.steer_deg", "deg"),
    (CUSTOM.replace("distance: 1.0", "distance: 1e308"), "maneuver.distance", "physical range"),
    (CUSTOM.replace("abrasion: 1.0", "abrasion: 1e308"), "maneuver.abrasion", "physical range"),
    (CUSTOM.replace("[20, 40, 60], distance", "[20, 1e-320, 60], distance"), "maneuver.speeds_kmh[1]", "subnormal"),
    (CUSTOM.replace("speed_weights: [1, 1, 1]", "speed_weights: [1, 1e308, 1]"), "objective.speed_weights[1]", "physical range"),
    (CUSTOM.replace("speed_weights: [1, 1, 1]", "speed_weights: [1, .nan, 1]"), "objective.speed_weights[1]", "finite"),
    (CUSTOM.replace("mass: 1500.0", "mass: .inf"), "vehicle.mass", "finite"),
    (CUSTOM.replace("bounds: [0.9, 1.1]", "bounds: [-1e308, 1e308]"), "design.variables[0]", "physical range"),
    (CUSTOM.replace("{name: front,", "{name: '',"), "vehicle.axles[0].name", "not a safe name"),
    (CUSTOM.replace("{name: front,", "{name: \"fr\\nont\","), "vehicle.axles[0].name", "not a safe name"),
    (CUSTOM.replace("{name: front,", "{name: " + "f" * 1_000 + ","), "vehicle.axles[0].name", "not a safe name"),
    (CUSTOM.replace("study: s", "study: .."), "study", "not a safe name"),
    (CUSTOM.replace("study: s", "study: ."), "study", "not a safe name"),
    (CUSTOM.replace("study: s", "study: a/b"), "study", "not a safe name"),
    (CUSTOM.replace("study: s", "study: " + "n" * 300), "study", "not a safe name"),
    (CUSTOM.replace("mass: 1500.0", "mass: 25:00"), "vehicle.mass", "25:00"),
    (CUSTOM.replace("mass: 1500.0", "mass: true"), "vehicle.mass", "valid number"),
    (SWEEP.replace("seed: 1\n  chunk_size", "seed: -1\n  chunk_size"), "sweep.seed", "greater than or equal to 0"),
    (SWEEP.replace("points: 100000 ", f"points: {MAX['sweep_points'] + 1} "), "sweep.points", "less than or equal"),
    (SWEEP.replace("samples: 1024", "samples: 1099511627776"), "sensitivity.sobol.samples", "less than or equal"),
    (SWEEP.replace("bounds_percent: 15}", "bounds: {mass: [-100.0, 30000.0]}}"), "sensitivity.sobol", "mass"),
    (SEARCH.replace("multistart: 8", "multistart: 10000000"), "search.multistart", "less than or equal to 1000"),
    (SEARCH.replace("multistart: 8", "grid_points: 1000000000"), "search.grid_points", "less than or equal"),
    (SEARCH.replace("trials: 200", "trials: 0"), "search.trials", "greater than or equal to 1"),
    (SEARCH.replace("trials: 200", "trials: 2000000000"), "search.trials", "less than or equal"),
    # the stages' time limits: positive seconds, at most 7 days
    (SWEEP.replace("  best: 10\n", "  best: 10\n  timeout_s: 0\n"), "sweep.timeout_s", "physical range [0.001, 604800] s"),
    (SWEEP.replace("  best: 10\n", "  best: 10\n  timeout_s: -5\n"), "sweep.timeout_s", "physical range"),
    (SWEEP.replace("  best: 10\n", "  best: 10\n  timeout_s: 1e9\n"), "sweep.timeout_s", "physical range"),
    (SWEEP.replace("  best: 10\n", "  best: 10\n  timeout_s: .nan\n"), "sweep.timeout_s", "finite"),
    (SWEEP.replace("  best: 10\n", "  best: 10\n  timeout_s: soon\n"), "sweep.timeout_s", "valid number"),
    (SWEEP.replace("  local: true\n", "  local: true\n  timeout_s: 0\n"), "sensitivity.timeout_s", "physical range"),
    (SWEEP.replace("  local: true\n", "  local: true\n  timeout_s: one hour\n"), "sensitivity.timeout_s", "valid number"),
    (MAIN.replace("bound: {}", "bound: {timeout_s: -1}"), "bound.timeout_s", "physical range"),
    (MAIN.replace("bound: {}", "bound: {timeout_s: .inf}"), "bound.timeout_s", "finite"),
]


@pytest.mark.parametrize("text, key, needle", CASES)
def test_absurd_input_is_one_line_naming_its_key(tmp_path, text, key, needle):
    msgs = messages(tmp_path, text)
    hit = [m for m in msgs if re.match(rf"^.+s\.yaml:\d+: {re.escape(key)}(\.|:)", m)]
    assert hit and any(needle in m for m in hit), msgs


def test_ranges_hold_the_shipped_presets():
    from models.presets import PRESETS

    for make in PRESETS.values():
        v = make()
        lo, hi, _ = RANGES["mass"]
        assert lo <= v.mass <= hi
        for a in v.axles:
            assert RANGES["cornering_stiffness"][0] <= a.cornering_stiffness <= RANGES["cornering_stiffness"][1]
            assert RANGES["load"][0] <= a.load <= RANGES["load"][1]


def test_subnormal_threshold_is_the_smallest_normal_double(tmp_path):
    ok = CUSTOM.replace("steer: 1.0}", f"steer: {sys.float_info.min!r}}}")  # the smallest normal double is accepted
    p = tmp_path / "s.yaml"
    p.write_text(ok)
    assert load_study(p).vehicle.axles[0].steer == sys.float_info.min
