"""The variants stage against separately run studies of each variant.

Each variant is written by hand as its own study file (axle_overrides of the
preset, or the preset's axles written out, with the modified numbers computed
here from the preset - not by the stage's ``vehicle_at``), run through the CLI's ``optim.pipeline.run`` and its baseline (or
optimum) compared with the comparison study's numbers. For the two-axle
wheelbase variant the separate study derives its loads by statics
(``two_axle_loads``), independently of the stage's load-sharing rule.
"""
import json

import numpy as np
import pytest

from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from optim import Caches, run
from optim.cli import run_main
from optim.core._optimize import solve
from optim.pipeline import load_study
from tests.optim.studies import write_study

# two speeds: every comparison below is per speed (and a matched circle per speed), so two prove it as well
# as more; each speed under the step steer is a circle of its own, whose friction limit every variant computes
SPEEDS = [30, 90]
RADIUS = 150.0


def run_study(tmp_path, data, figures=False):
    f = write_study(tmp_path, data, f"{data['study']}.yaml")
    out = run(f, tmp_path / data["study"], {"figures": figures}).out  # the numbers and the report; PNGs where asked
    return json.loads((out / "results.json").read_text())


# the owner of the separate studies' problem graphs and IPOPT solvers, never the stage's (``run`` makes its own):
# they differ from each other only in numbers, so they share one graph per maneuver kind (the engine's reuse,
# tested in tests/optim/solvers/test_ipopt_reuse.py) instead of building it again for each study
SEPARATE = Caches()


def solve_study(tmp_path, data):
    """A separate study's core results (baseline, optimum), from its own file, without writing a report."""
    return solve(load_study(write_study(tmp_path, data, f"{data['study']}.yaml")), caches=SEPARATE).to_dict()


def maneuver(kind):
    return {"kind": kind, "steer_deg": 1.0, "radius": RADIUS, "speeds_kmh": SPEEDS}


def test_two_axle_variants_equal_separate_studies(tmp_path):
    veh = light_commercial_vehicle()
    comparison = {
        "study": "cmp2", "vehicle": {"preset": "light_commercial_vehicle"}, "maneuver": maneuver("step_steer"),
        "variants": {"claim": "test", "radius": RADIUS, "items": [
            {"name": "soft", "modify": [{"name": "cornering_stiffness_scale", "value": 0.5}]},
            {"name": "long", "modify": [{"name": "wheelbase_scale", "value": 1.1}]},
            {"name": "rear soft", "modify": [{"name": "cornering_stiffness", "axle": "rear", "scale": 0.8}]},
        ]},
    }
    res = run_study(tmp_path, comparison)["variants"]["cases"]
    overrides = {
        "soft": {a.name: {"cornering_stiffness": 0.5 * a.cornering_stiffness} for a in veh.axles},
        "long": {a.name: {"x": 1.1 * a.x} for a in veh.axles},  # loads: statics in optim.study
        "rear soft": {"rear": {"cornering_stiffness": 0.8 * veh.axles[1].cornering_stiffness}},
    }
    bases = {kind: solve_study(tmp_path, {"study": f"base_{kind}", "vehicle": {"preset": "light_commercial_vehicle"},
                                          "maneuver": maneuver(kind)})["baseline"]["axle_wear"] for kind in ("step_steer", "fixed_path")}
    for name, ov in overrides.items():
        for kind in ("step_steer", "fixed_path"):
            alone = solve_study(tmp_path, {"study": f"alone_{kind}_{name.replace(' ', '_')}",
                                           "vehicle": {"preset": "light_commercial_vehicle", "axle_overrides": ov},
                                           "maneuver": maneuver(kind)})
            got = res[name]["kinds"][kind]
            np.testing.assert_allclose(got["wear"], alone["baseline"]["wear"], rtol=1e-10)
            np.testing.assert_allclose(got["axle_wear"], alone["baseline"]["axle_wear"], rtol=1e-10)
            np.testing.assert_allclose(got["steer"], alone["baseline"]["steer"], rtol=1e-10)
            base = bases[kind]
            want = [100 * (w - w0) / w0 for w, w0 in zip(alone["baseline"]["axle_wear"], base)]
            np.testing.assert_allclose(got["axle_wear_change_percent"], want, rtol=1e-8, atol=1e-9)


def linear_vehicle(vehicle, **axle_changes):
    """The preset's numbers written out as a vehicle of its own, on linear tyres without a tyre file, with
    ``axle_changes`` (axle -> {field: value}) typed over them."""
    return {"mass": vehicle.mass, "yaw_inertia": vehicle.yaw_inertia, "axles": [
        {"name": a.name, "x": a.x, "cornering_stiffness": a.cornering_stiffness, "steer": a.steer, "load": a.load,
         "tyres": a.tyres} | axle_changes.get(a.name, {}) for a in vehicle.axles]}


def test_optimised_four_axle_variant_equals_separate_optimisation(tmp_path):
    """A variant with ``optimise: true`` equals a separate study of the variant vehicle with the same design block.
    The four-axle preset's numbers on linear tyres without a file: what is compared is the optimised variant,
    and without a file neither the tyres stage nor the Magic Formula twin (tested below) runs."""
    veh = heavy_passenger_vehicle()
    design = {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]}
    comparison = {
        "study": "cmp4", "vehicle": linear_vehicle(veh), "maneuver": maneuver("step_steer"),
        "design": design, "objective": {"measure": "max_axle"},
        "variants": {"claim": "test", "radius": RADIUS, "items": [
            {"name": "soft rear1", "modify": [{"name": "cornering_stiffness", "axle": "rear1", "scale": 0.7}], "optimise": True},
            {"name": "less steer", "modify": [{"name": "steer", "axle": "front2", "scale": 0.86}]},
        ]},
    }
    res = run_study(tmp_path, comparison)["variants"]["cases"]
    for kind in ("step_steer", "fixed_path"):
        alone = solve_study(tmp_path, {
            "study": f"alone4_{kind}", "maneuver": maneuver(kind), "design": design, "objective": {"measure": "max_axle"},
            "vehicle": linear_vehicle(veh, rear1={"cornering_stiffness": 0.7 * veh.axles[2].cornering_stiffness})})
        got = res["soft rear1"]["kinds"][kind]
        assert got["design"]["steer[front2]"] == pytest.approx(alone["optimum"]["design"]["steer[front2]"], rel=1e-7)
        np.testing.assert_allclose(got["wear"], alone["optimum"]["wear"], rtol=1e-6)
        alone_s = solve_study(tmp_path, {
            "study": f"alone4s_{kind}", "maneuver": maneuver(kind),
            "vehicle": linear_vehicle(veh, front2={"steer": 0.86 * veh.axles[1].steer})})
        np.testing.assert_allclose(res["less steer"]["kinds"][kind]["wear"], alone_s["baseline"]["wear"], rtol=1e-10)
        assert got["wear"] != res["original"]["kinds"][kind]["wear"]  # the variant moved the optimum's wear


def test_matched_radius_is_the_base_step_steer_circle(tmp_path):
    """radius: matched drives, at each speed, the circle V/omega of the base under the step steer:
    the base's fixed_path numbers then equal its step_steer numbers."""
    data = run_study(tmp_path, {"study": "matched", "vehicle": {"preset": "light_commercial_vehicle"},
                                "maneuver": maneuver("step_steer"),
                                "variants": {"claim": "test", "items": [{"name": "long", "modify": [{"name": "wheelbase_scale", "value": 1.1}]}]}})
    yaw = data["baseline"]["yaw_rate"]
    radii = [v / w for v, w in zip(data["maneuver"]["speeds"], yaw)]
    np.testing.assert_allclose(data["variants"]["radii"], radii, rtol=1e-12)
    base = data["variants"]["cases"]["original"]["kinds"]
    np.testing.assert_allclose(base["fixed_path"]["wear"], base["step_steer"]["wear"], rtol=1e-9)
    # a two-axle vehicle scaled about its CG keeps its loads shares: same forces on the same circle, same wear
    np.testing.assert_allclose(data["variants"]["cases"]["long"]["kinds"]["fixed_path"]["wear"], base["fixed_path"]["wear"], rtol=1e-9)


def test_verdicts_from_expectations(tmp_path):
    """Wheelbase x 1.1 of the van: step_steer wear falls (the same input turns it less), fixed_path does not
    change - 'lower' holds only under the fixed input; the rear axle wears most under both."""
    data = run_study(tmp_path, {"study": "verdict", "vehicle": {"preset": "light_commercial_vehicle"},
                                "maneuver": maneuver("step_steer"),
                                "variants": {"claim": "longer wears less", "items": [
                                    {"name": "long", "modify": [{"name": "wheelbase_scale", "value": 1.1}],
                                     "expect": {"change": "lower", "worst_axle": "rear"}}]}})
    v = data["variants"]
    assert v["holds"] == {"step_steer": True, "fixed_path": False}
    assert v["verdict"] == "holds only under the fixed-input comparison"
    report = (tmp_path / "verdict" / "report.md").read_text()
    assert "**holds only under the fixed-input comparison** with linear tyres" in report
    assert "longer wears less" in report
    # the same claim judged with the preset's Magic Formula tyres, side by side, each naming what it rests on
    models = v["tyre_models"]
    assert list(models) == ["linear", "magic_formula"]
    assert models["linear"]["verdict"] == v["verdict"] and models["linear"]["checks"] == v["checks"]
    for m, text in (("linear", "linear tyres"), ("magic_formula", "Magic Formula tyres")):
        rests = models[m]["rests_on"]
        assert "preset `light_commercial_vehicle`" in rests and "1.11 / 1.21 t" in rests and "van_225_75R16.tir" in rests
        assert f"**{models[m]['verdict']}** with {text}" in report and rests in report


@pytest.mark.parametrize("block,needle", [
    ({"claim": "x", "items": [{"name": "a", "modify": [{"name": "steer", "axle": "middle", "scale": 0.9}]}]},
     "variants.items[0].modify[0].axle: no axle 'middle'"),
    ({"claim": "x", "items": [{"name": "a", "modify": [{"name": "cg_shift", "scale": 0.9}]}]},
     "variants.items[0].modify[0].scale: 'cg_shift' is 0 originally"),
    ({"claim": "x", "items": [{"name": "a", "optimise": True}]}, "variants.items[0].optimise: optimise needs a design block"),
    ({"claim": "x", "items": [{"name": "a", "modify": [{"name": "steer", "axle": "front", "value": 1.0, "scale": 2.0}]}]},
     "variants.items[0].modify[0]: give exactly one of value or scale"),
    ({"claim": "x", "items": [{"name": "a", "modify": [{"name": "cornering_stiffness_scale", "value": 0.3}]}]},
     "above its critical speed"),
    ({"claim": "x", "reference": "nope"}, "variants.reference: no case 'nope'"),
])
def test_bad_variants_block_is_one_line_error(tmp_path, capsys, block, needle):
    f = write_study(tmp_path, {"study": "bad", "vehicle": {"preset": "light_commercial_vehicle"},
                                      "maneuver": {"kind": "step_steer", "steer_deg": 0.3, "speeds_kmh": [60, 140]},
                                      "variants": block}, "bad.yaml")
    assert run_main([str(f), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert needle in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_bad_transient_block_is_one_line_error(tmp_path, capsys):
    f = write_study(tmp_path, {"study": "badt", "vehicle": {"preset": "light_commercial_vehicle"},
                                       "maneuver": {"kind": "fixed_path", "radius": 100.0, "speeds_kmh": [60]},
                                       "transient": {"speeds_kmh": [60], "expect": {"worst_axle": "middle"}}}, "badt.yaml")
    assert run_main([str(f), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "transient: the step response needs maneuver.steer_deg" in err
    assert "transient.expect.worst_axle: no axle 'middle'" in err
    assert not (tmp_path / "out").exists()


def test_magic_formula_verdict_equals_a_separate_magic_formula_study(tmp_path):
    """The stage's Magic Formula twin of a comparison equals the same comparison run as its own study on
    ``tyre_model: magic_formula``: the twin is the preset on the file's formula, nothing else. On a fixed
    circle (no matched radii) a two-axle vehicle scaled about its CG wears the same under any tyre model
    (statics fix the forces), and under the step steer the longer one turns less."""
    block = {"claim": "longer wears less", "radius": RADIUS, "items": [
        {"name": "long", "modify": [{"name": "wheelbase_scale", "value": 1.1}], "expect": {"change": "lower"}}]}
    linear = run_study(tmp_path, {"study": "lin", "vehicle": {"preset": "light_commercial_vehicle"},
                                  "maneuver": maneuver("step_steer"), "variants": block})["variants"]
    sat = run_study(tmp_path, {"study": "sat", "vehicle": {"preset": "light_commercial_vehicle", "tyre_model": "magic_formula"},
                               "maneuver": maneuver("step_steer"), "variants": block})["variants"]
    twin, own = linear["tyre_models"]["magic_formula"], sat["tyre_models"]["magic_formula"]
    assert list(sat["tyre_models"]) == ["magic_formula", "linear"]
    for kind in ("step_steer", "fixed_path"):
        np.testing.assert_allclose(twin["cases"]["long"][kind]["axle_wear"], sat["cases"]["long"]["kinds"][kind]["axle_wear"], rtol=1e-9)
        assert twin["holds"][kind] == own["holds"][kind]
    assert abs(twin["cases"]["long"]["fixed_path"]["total_change_percent"]) < 1e-6
    assert twin["cases"]["long"]["step_steer"]["total_change_percent"] < -5
    assert twin["verdict"] == "holds only under the fixed-input comparison"


def test_an_optimum_that_was_not_found_fails_its_checks(tmp_path):
    """With IPOPT stopped after one iteration the optimised case has no optimum: its checks fail and say why,
    whatever the numbers at the unconverged point would suggest."""
    data = run_study(tmp_path, {
        "study": "stopped", "vehicle": {"preset": "heavy_passenger_vehicle"}, "maneuver": maneuver("step_steer"),
        "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [-1.0, 1.0]}]},
        "objective": {"measure": "total"}, "solver": {"max_iter": 1},
        "variants": {"claim": "x", "radius": RADIUS, "items": [
            {"name": "opt", "optimise": True, "expect": {"change": "lower", "tolerance_percent": 0.1}}]}})
    v = data["variants"]
    for _model, r in v["tyre_models"].items():
        for kind in ("step_steer", "fixed_path"):
            status = r["cases"]["opt"][kind]["solver_status"]
            assert status != "Solve_Succeeded"
            (c,) = r["checks"][kind]
            assert not c["holds"] and c["value"] == f"the optimisation did not converge ({status})"


def test_the_variants_and_tyres_sections_are_typed_and_read_back(tmp_path):
    """``StageResult.data`` of both stages is its typed section: ``to_dict()`` is the results.json section
    and ``from_dict`` reads it back to the same thing."""
    import json as _json

    from optim.runtime._output import _clean
    from optim.stages import _tyres as tyres
    from optim.stages import _variants as variants
    from optim.stages import section_type

    f = write_study(tmp_path, {"study": "typed", "vehicle": {"preset": "light_commercial_vehicle"},
                                        "maneuver": maneuver("step_steer"),
                                        "variants": {"claim": "x", "items": [{"name": "long", "modify": [{"name": "wheelbase_scale", "value": 1.1}]}]}}, "typed.yaml")
    result = run(f, tmp_path / "typed", {"figures": False})
    res = _json.loads((result.out / "results.json").read_text())
    for stage in (variants, tyres):
        data = result.stages[stage.KEY].data
        assert isinstance(data, stage.SECTION) and section_type(stage.KEY) is stage.SECTION
        as_json = _json.loads(_json.dumps(_clean(data.to_dict())))
        assert as_json == res[stage.KEY] and list(as_json) == list(res[stage.KEY])
        assert _json.loads(_json.dumps(_clean(stage.SECTION.from_dict(res[stage.KEY]).to_dict()))) == res[stage.KEY]
    assert result.stages["variants"].data.tyre_models["magic_formula"].verdict == res["variants"]["tyre_models"]["magic_formula"]["verdict"]
