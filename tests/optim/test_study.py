"""The study file: what is accepted, and one clear line per problem for what is not."""
import math
import textwrap

import pytest

from optim import StudyError
from optim.pipeline import load_study

GOOD = """\
study: s
vehicle:
  mass: 1500.0
  yaw_inertia: 2500.0
  axles:
    - {name: front, x: 1.2, cornering_stiffness: 120000.0, steer: 1.0}
    - {name: rear, x: -1.4, cornering_stiffness: 110000.0}
maneuver:
  kind: step_steer
  steer_deg: 1.0
  speeds_kmh: [20, 40, 60]
design:
  variables:
    - {name: wheelbase_scale, bounds: [0.9, 1.1]}
objective: {measure: total}
"""


def write(tmp_path, text):
    p = tmp_path / "study.yaml"
    p.write_text(textwrap.dedent(text))
    return p


def errors_of(tmp_path, text):
    with pytest.raises(StudyError) as exc:
        load_study(write(tmp_path, text))
    return exc.value.messages


def test_good_study_resolves_to_si_units(tmp_path):
    st = load_study(write(tmp_path, GOOD))
    assert st.maneuver.speeds == pytest.approx((20 / 3.6, 40 / 3.6, 60 / 3.6))
    assert st.maneuver.steer == pytest.approx(math.radians(1.0))
    # two-axle loads from statics: F_f = M g b / L
    front, rear = st.vehicle.axles
    assert front.load == pytest.approx(1500 * 9.81 * 1.4 / 2.6)
    assert rear.load == pytest.approx(1500 * 9.81 * 1.2 / 2.6)
    assert st.vehicle.resolved_reference_load == pytest.approx(1500 * 9.81 / 2)


def test_misspelt_key_names_key_line_and_suggestion(tmp_path):
    msgs = errors_of(tmp_path, GOOD.replace("cornering_stiffness: 110000.0", "corering_stiffness: 110000.0"))
    assert any("study.yaml:7:" in m and "vehicle.axles[1]" in m and "did you mean 'cornering_stiffness'" in m for m in msgs), msgs


def test_all_errors_reported_at_once(tmp_path):
    text = GOOD.replace("mass: 1500.0", "mass: -3").replace("[20, 40, 60]", "[20, 0, 60]").replace("bounds: [0.9, 1.1]", "bounds: [1.1, 0.9]")
    msgs = errors_of(tmp_path, text)
    joined = "\n".join(msgs)
    assert "vehicle.mass" in joined and "maneuver.speeds_kmh[1]" in joined and "inverted" in joined, msgs
    assert all("\n" not in m for m in msgs)


@pytest.mark.parametrize("text, needle", [
    ("study: s\nvehicle: [1, 2\n", "malformed YAML"),
    ("study: !!python/object:os.system {}\n", "malformed YAML"),
    (GOOD.replace("mass: 1500.0", "mass: heavy"), "vehicle.mass"),
    (GOOD.replace("    - {name: rear, x: -1.4, cornering_stiffness: 110000.0}\n", ""), "at least two axles"),
    (GOOD.replace("steer_deg: 1.0", "steer_deg: 1.0\n  bogus: 3"), "unknown key 'bogus'"),
    (GOOD.replace("  steer_deg: 1.0\n", ""), "needs steer_deg"),
    (GOOD.replace("study: s", "study: s\nstudy: t"), "duplicate key"),
    (GOOD.replace("[20, 40, 60]", "[20, 400, 450]").replace("cornering_stiffness: 110000.0", "cornering_stiffness: 60000.0"), "critical speed"),
    (GOOD.replace("wheelbase_scale, bounds", "steer, bounds"), "needs an axle"),
    (GOOD.replace("measure: total}", "measure: total, axles: [middle]}"), "no axle 'middle'"),
    (GOOD.replace("measure: total}", "measure: total, speed_weights: [1, 2]}"), "2 weights for 3 speeds"),
])
def test_bad_input_gives_one_line_error(tmp_path, text, needle):
    msgs = errors_of(tmp_path, text)
    assert any(needle in m for m in msgs), msgs


def test_unknown_preset_with_a_roll_metric_constraint_names_the_preset(tmp_path):
    # without a vehicle the roll metric's own check cannot run: the one problem is the preset
    text = """\
    study: p
    vehicle: {preset: no_such_vehicle}
    maneuver: {kind: fixed_path, radius: 80.0, speeds_kmh: [30]}
    design:
      variables:
        - {name: wheelbase_scale, bounds: [0.9, 1.1]}
      constraints:
        - {metric: srt, min: 0.35}
    """
    msgs = errors_of(tmp_path, text)
    assert len(msgs) == 1 and "study.yaml:2:" in msgs[0] and "unknown preset 'no_such_vehicle'" in msgs[0], msgs


def test_missing_file(tmp_path):
    with pytest.raises(StudyError, match="no such study file"):
        load_study(tmp_path / "nope.yaml")


FOUR_AXLE = """\
study: four
vehicle:
  mass: 20000.0
  yaw_inertia: 2.0e5
  axles:
    - {name: a1, x: 3.0, cornering_stiffness: 3.0e5, steer: 1.0, load: LOAD1}
    - {name: a2, x: 1.5, cornering_stiffness: 3.0e5, steer: 0.6, load: 49050.0}
    - {name: a3, x: -2.0, cornering_stiffness: 3.0e5, load: 49050.0}
    - {name: a4, x: -3.5, cornering_stiffness: 3.0e5, load: 49050.0}
maneuver: {kind: fixed_path, radius: 80.0, speeds_kmh: [30]}
"""


def test_inconsistent_loads_say_where_the_cg_is(tmp_path):
    # equal loads put the resultant at mean(x) = -0.25 m: not in equilibrium about the CG
    msgs = errors_of(tmp_path, FOUR_AXLE.replace("LOAD1", "49050.0"))
    assert any("CG at x = -0.2500 m" in m for m in msgs), msgs


def test_more_axles_need_loads(tmp_path):
    msgs = errors_of(tmp_path, FOUR_AXLE.replace(", load: LOAD1", ""))
    assert any("vehicle.axles[0].load" in m and "load is required" in m for m in msgs), msgs


def test_loads_in_equilibrium_are_accepted(tmp_path):
    # solve a1 and a2 loads by hand so that sum F = M g and sum x F = 0
    W = 20000 * 9.81
    F3 = F4 = 49050.0
    # F1 + F2 = W - F3 - F4 ; 3 F1 + 1.5 F2 = 2 F3 + 3.5 F4
    rest, moment = W - F3 - F4, 2.0 * F3 + 3.5 * F4
    F1 = (moment - 1.5 * rest) / 1.5
    F2 = rest - F1
    text = FOUR_AXLE.replace("LOAD1", repr(F1)).replace("load: 49050.0}\n    - {name: a3", f"load: {F2!r}}}\n    - {{name: a3", 1)
    st = load_study(write(tmp_path, text))
    assert [a.load for a in st.vehicle.axles] == pytest.approx([F1, F2, F3, F4])


def test_preset_with_overrides(tmp_path):
    text = """\
    study: p
    vehicle:
      preset: heavy_passenger_vehicle
      axle_overrides: {front2: {steer: 0.5}}
    maneuver: {kind: fixed_path, radius: 100.0, speeds_kmh: [40]}
    """
    st = load_study(write(tmp_path, text))
    assert st.vehicle.axles[1].steer == 0.5
    msgs = errors_of(tmp_path, text.replace("front2", "front9"))
    assert any("no axle 'front9'" in m for m in msgs)
    msgs = errors_of(tmp_path, text.replace("steer: 0.5", "stear: 0.5"))
    assert any("axle_overrides.front2.stear" in m and "did you mean 'steer'" in m for m in msgs), msgs
