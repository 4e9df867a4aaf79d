"""The tyres, tread-life and turning-circle stages return typed sections: ``to_dict()`` is exactly what
results.json holds (the same keys in the same order), ``from_dict`` reads it back, and the typed fields
agree with what they are computed from, recomputed here by hand. One run of a truck study shared by
the tests: a steered tag axle on a 200 m circle, with a tread-life block, a convex bound and a step
response whose claim the tyres stage checks under both tyre models."""
import json

import numpy as np
import pytest
import yaml

from optim import run
from optim.stages import _turning_circle as turning_circle
from optim.stages import _tyres as tyres
from optim.stages import _wear as wear
from tests.optim.test_stage_sections import assert_section_is_results_json

STUDY = {
    "study": "packages",
    "vehicle": {"preset": "nordic_6x2_tag"},
    "maneuver": {"kind": "fixed_path", "radius": 200.0, "steer_deg": 1.0, "speeds_kmh": [20, 50, 80]},
    "design": {"variables": [{"name": "steer", "axle": "tag", "bounds": [-1.0, 0.5]}]},
    "wear": {},
    "bound": {},
    "transient": {"speeds_kmh": [40], "duration": 2.0, "points": 21, "expect": {"worst_axle": "front"}},
}
STAGES = [tyres, wear, turning_circle]


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    folder = tmp_path_factory.mktemp("packages")
    (folder / "s.yaml").write_text(yaml.safe_dump(STUDY))
    result = run(folder / "s.yaml", folder / "out", workers=0, figures=False)
    return result, json.loads(result.results_json.read_text())


@pytest.mark.parametrize("stage", STAGES, ids=lambda s: s.KEY)
def test_the_typed_section_is_the_results_json_section(done, stage):
    assert_section_is_results_json(*done, stage)


def test_each_tread_life_is_the_tread_over_the_wear_rate(done):
    """life [km] = tread mass / (friction work per tyre [J/m] x coefficient [mg/kJ] x 1e-6 kg/km per (J/m mg/kJ));
    the first tyres to replace are those of the shortest life."""
    w = done[0].stages["wear"].data
    k = w.abrasion_mg_per_kJ
    assert k.low <= k.coefficient <= k.high and k.source
    assert len(w.designs) == 3  # the study's optimum, the tread-life optimum, the baseline
    for name, lives in w.designs.items():
        for a in lives:
            assert a.tread_life_km == pytest.approx(a.tread_mass_kg / (a.friction_work_per_tyre * k.coefficient * 1e-6), rel=1e-12)
            assert a.tread_life_km_range == pytest.approx([a.tread_life_km * k.coefficient / k.high,
                                                           a.tread_life_km * k.coefficient / k.low], rel=1e-12)
        first = min(lives, key=lambda a: a.tread_life_km)
        assert (w.first_worn[name].axle, w.first_worn[name].km) == (first.axle, first.tread_life_km)
    optimum, tread_life, _ = w.designs  # the tread-life optimum keeps the first tyres at least as long
    assert w.first_worn[tread_life].km >= w.first_worn[optimum].km * (1 - 1e-9)


def test_the_tyres_comparison_follows_from_its_per_axle_numbers(done):
    t = done[0].stages["tyres"].data
    for table in (t.baseline, t.optimum):
        for model in (table.linear, table.magic_formula):
            assert model.total_wear == pytest.approx([sum(row) for row in model.wear], rel=1e-12)
        for j, d in enumerate(table.linear_model_wear_difference):
            assert d == pytest.approx(table.linear.total_wear[j] / table.magic_formula.total_wear[j] - 1, rel=1e-9)
            assert table.flagged[j] == (abs(d) > t.flag_threshold)
    assert [a.name for a in t.axles] == ["front", "drive", "tag"] and [a.tyres for a in t.axles] == [2, 4, 2]
    for model, r in t.optimum_by_model.items():
        assert r.success, model
        assert r.objective_change_percent == pytest.approx(100 * (r.objective / r.objective_baseline - 1), rel=1e-12)
    b = t.bounds
    # the preset's tyres are linear (their files saturating): the bound stage's section has the linear bound
    assert b.vehicle == "optimum" and b.linear.bound is None and b.linear.in_section == "bound" and "bound" in done[1]
    assert b.linear.objective["optimum"] < b.linear.objective["baseline"] and b.linear.steerable == ["front", "tag"]
    # both bounds are the small-angle model's, the objectives the exact kinematics' (the preset's): said so
    assert (b.basis.kinematics, b.basis.study_kinematics, b.basis.applies) == ("small_angle", "exact", False)
    c = t.settled_claim
    assert set(c) == {"linear", "magic_formula"} and t.transient_speeds == pytest.approx([40 / 3.6])
    for claim in c.values():
        worst = [["front", "drive", "tag"][int(np.argmax(row))] for row in claim.wear]
        assert claim.worst_axle == worst and claim.holds == all(w == "front" for w in worst)


def test_the_turning_circle_agrees_with_its_own_eu_check(done):
    """The wall-to-wall radius at lock is computed twice (the turning circle, the EU check's numeric function);
    the verdict follows from the directive's two radii."""
    tc = done[0].stages["turning_circle"].data
    for at in (tc, tc.optimum):
        eu = at.eu_96_53
        assert eu.wall_to_wall_radius_at_lock == pytest.approx(at.wall_to_wall_radius, rel=1e-9)
        assert at.inner_radius < at.kerb_to_kerb_radius < at.wall_to_wall_radius
        assert eu.passes == (eu.wall_to_wall_radius_at_lock <= eu.outer_radius_limit
                             and eu.inner_radius_at_12_5m is not None and eu.inner_radius_at_12_5m >= eu.inner_radius_limit)
        sp = at.swept_path
        assert sp.radius == 12.5 and sp.turn_deg == 90.0 and sp.swept_width > 0 and sp.swept_width_steer_tyre_guided > 0
