"""The variants' verdict text follows from the computed numbers, not from the name of the comparison."""
import pytest

from optim.analyses.variants._verdicts import _optimum_lines

NAMES4 = ["front1", "front2", "rear1", "rear2"]
X4 = [3.6325, 1.7025, -1.9675, -3.3675]


def data(kind, r, names=NAMES4):
    return {"axles": names, "cases": {"original": {"optimise": True, "kinds": {kind: r}}}}


def case(x=X4, gains=(1.0, 0.8, 0.0, 0.0), ay=-4.0, design=0.3, bound=True):
    r = {"x": list(x), "steer_gains": list(gains), "design": {"steer[front2]": design},
         "lateral_acceleration_change_from_original_percent": ay, "total_change_from_original_percent": -12.0,
         "active_bounds": [{"variable": "steer[front2]", "side": "lower", "bound": 0.3}] if bound else []}
    return r


def test_fixed_input_bound_names_the_computed_turning_loss():
    (line,) = _optimum_lines(data("step_steer", case(ay=-4.0)))
    assert "lower bound 0.3" in line and "-4.0 % lateral acceleration" in line and "-12.0 %" in line


def test_fixed_input_bound_without_less_turning_claims_nothing_more():
    (line,) = _optimum_lines(data("step_steer", case(ay=+1.0)))
    assert line.endswith("lower bound 0.3.") and "turning less" not in line


def test_a_bound_on_the_same_circle_is_only_reported():
    lines = _optimum_lines(data("fixed_path", case(design=0.3)))
    assert lines[0].endswith("lower bound 0.3.")


@pytest.mark.parametrize("x, centre", [
    (X4, (X4[2] + X4[3]) / 2),  # 4 axles: the rear tandem's centre line
    ([3.6, 1.7, -1.5, -2.8, -4.1], (-1.5 - 2.8 - 4.1) / 3),  # a rear triple: its middle
])
def test_kinematic_relation_uses_the_rear_group_centre(x, centre):
    names = [f"a{i}" for i in range(len(x))]
    r = case(x=x, gains=[1.0, 0.8] + [0.0] * (len(x) - 2), bound=False)
    r["design"] = {f"steer[{names[1]}]": 0.7}
    (line,) = _optimum_lines(data("fixed_path", r, names))
    kin = (x[1] - centre) / (x[0] - centre)  # small-angle Ackermann: each steer angle ~ distance to the turn centre
    assert f"is {kin:.4f}" in line and f"x = {centre:+.3f} m" in line


def test_no_kinematic_line_when_the_second_axle_is_behind_the_cg():
    """A 3-axle truck's second axle is the first of the rear tandem: there is no second front axle to relate."""
    x = [3.4, -1.0, -2.3]
    r = case(x=x, gains=[1.0, 0.0, 0.0], bound=False)
    r["design"] = {"steer[rear1]": 0.1}
    assert _optimum_lines(data("fixed_path", r, ["front", "rear1", "rear2"])) == []


def test_checks_take_the_study_files_typed_expectations():
    """``check`` reads the validated ``ExpectSpec`` (defaults and all), computing each change by hand here."""
    from optim.analyses.variants._verdicts import check
    from optim.schema import ExpectSpec

    r = {"axle_wear": [9.0, 11.0, 20.0, 20.0], "reference_axle_wear": [10.0, 10.0, 20.0, 21.0],
         "axle_wear_change_percent": [-10.0, 10.0, 0.0, 100 * (20 - 21) / 21], "wear": [[1.0, 2.0, 3.0, 2.5]]}
    got = check([ExpectSpec(change="lower", axles=["front1"]), ExpectSpec(worst_axle="rear1"),
                 ExpectSpec(about_percent=-2.4, axles=["rear1", "rear2"], tolerance_percent=0.5),
                 ExpectSpec(change="none", change_of="total")], "c", r, NAMES4, [10.0])
    assert [c["holds"] for c in got] == [True, True, True, True]
    assert got[0]["value"] == "front1 -10.0 %" and "below -2 %" in got[0]["check"]  # the default tolerance, 2 %
    assert got[2]["value"] == f"{100 * (40 - 41) / 41:+.1f} %"
    assert got[3]["value"] == f"total {100 * (60 - 61) / 61:+.1f} %"
