"""The route's designs on the axles' Magic Formula tyres: stations as the force and moment balance solved by
fsolve, the objective as the sum over stations, no tyre files no check, results.json as the typed section."""
import json
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from models.axles import on_tyre_model
from models.tyres import MagicFormula
from optim.cli import run_main
from optim.pipeline import load_study
from optim.routes import _duty as duty
from optim.routes import _magic_formula as magic_formula
from optim.routes import build
from optim.routes._evaluate import baseline
from optim.routes._loadcases import LoadCase
from optim.routes._stations import station_values
from tests.models.test_route_newton import balance_fsolve  # the exact single track's balance, by fsolve

G = 9.81
STUDY = {
    "study": "route_mf_test",
    "vehicle": {"preset": "heavy_passenger_vehicle"},
    "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [60.0]},
    "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
    "objective": {"measure": "total"},
    "route": {"routes": [{"name": "bends", "segments": [
        {"length": 60.0, "radius": 12.0, "speed_kmh": 15.0},
        {"length": 50.0, "straight": True, "speed_kmh": 40.0},
        {"length": 150.0, "radius": -80.0, "speed_kmh": 40.0}]}],
        "longitudinal": {"rolling_resistance": 0.0}, "optimise": False, "global_check": 0},
}


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mf")
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(STUDY, sort_keys=False))
    study = load_study(path)
    block = study.block("route")
    routes = [build(r, block.profile, folder) for r in block.routes]
    # the balance below has no load transfer and exact kinematics
    vehicle = replace(study.vehicle, cg_height=0.0, load_transfer=None, kinematics="exact")
    return study, block, routes, LoadCase("flat", 1.0, vehicle), path


def test_magic_formula_stations_are_the_balance_solved_by_fsolve(setup):
    study, block, routes, lc, _ = setup
    (mf,), why = magic_formula.magic_formula_cases([lc])
    assert why is None and all(isinstance(a.tyre, MagicFormula) for a in mf.vehicle.axles)
    route = routes[0]
    x0 = baseline(study)  # the preset's own steer gains: the vehicle's axles as they are
    st = station_values(x0, route, mf, block, study)
    vehicle = mf.vehicle
    picks = [int(np.argmax(np.abs(route.curvature))), int(np.argmin(route.curvature)), route.n // 2]
    for k in picks:
        if route.curvature[k] == 0:
            continue
        beta, delta, _ = balance_fsolve(vehicle, route.curvature[k], route.speed[k],
                                        [st["beta"][0, k], st["steer"][0, k], 0.0])
        assert st["beta"][0, k] == pytest.approx(beta, abs=1e-9)
        assert st["steer"][0, k] == pytest.approx(delta, abs=1e-9)


def test_the_objective_on_both_models_is_the_sum_over_stations(setup):
    """One route and load case: the objective is every axle's Eq. 11 index (measure total) or friction work
    (measure friction_work) summed over the stations, over the distance; the linear one is also the duty
    cycle's casadi graph at the same design."""
    study, block, routes, lc, _ = setup
    x0 = baseline(study)
    (route,) = routes
    (mf_case,), _ = magic_formula.magic_formula_cases([lc])
    for measure, keys in (("total", ("wear",)), ("friction_work", ("lateral_work", "longitudinal_work"))):
        mf, why = magic_formula.evaluate(study, routes, [lc], block, measure, {"baseline": x0})
        assert why is None and mf is not None
        for case, got in ((lc, mf.objective_linear["baseline"]), (mf_case, mf.objective_magic_formula["baseline"])):
            st = station_values(x0, route, case, block, study)
            by_hand = sum(float(np.dot(st[k].sum(axis=0), route.ds)) for k in keys)
            assert got == pytest.approx(by_hand / route.distance, rel=1e-12)
        prob = duty.build(study, routes, [lc], block, measure, (0, 1, 2, 3))
        assert mf.objective_linear["baseline"] == pytest.approx(prob.objective_value(x0), rel=1e-9)
    (row,) = mf.cases
    assert row.stations_without_steady_state == 0 and row.worst_curvature is None
    # the 12 m bend at 15 km/h saturates the tyres: the two models differ there
    assert 0.0 < row.flagged_work_share <= 1.0
    assert mf.saving_linear_percent is None and mf.saving_holds is None  # no optimum to compare


def test_without_tyre_files_the_check_is_skipped(setup):
    study, block, routes, lc, _ = setup
    plain = replace(lc, vehicle=replace(lc.vehicle, axles=tuple(replace(a, tyre=None) for a in lc.vehicle.axles)))
    with pytest.raises(ValueError):
        on_tyre_model(plain.vehicle, "magic_formula")
    mf, why = magic_formula.evaluate(study, routes, [plain], block, "total", {"baseline": baseline(study)})
    assert mf is None and "no tyre file" in why
    assert magic_formula.markdown(mf, why).startswith("**On Magic Formula tyres:** not checked:")


def test_results_json_carries_the_typed_sections_names(setup, tmp_path):
    *_, path = setup
    data = yaml.safe_load(Path(path).read_text())
    data["route"]["optimise"] = True
    study = tmp_path / "study.yaml"
    study.write_text(yaml.safe_dump(data, sort_keys=False))
    out = tmp_path / "out"
    assert run_main([str(study), "--out", str(out), "--no-figures"]) == 0
    res = json.loads((out / "results.json").read_text())["route_magic_formula"]
    assert set(res) == {f.name for f in fields(magic_formula.RouteMagicFormula)}
    assert set(res["objective_linear"]) == {"baseline", "duty_optimum"}
    row = res["cases"][0]
    assert set(row) <= {f.name for f in fields(magic_formula.CaseOnMagicFormula)}
    assert {"axles", "flagged_work_share", "stations_without_steady_state"} <= set(row)
    got = magic_formula.RouteMagicFormula.from_dict(res)
    assert got.saving_holds == ((got.saving_magic_formula_percent < 0) == (got.saving_linear_percent < 0))
    text = (out / "report.md").read_text()
    assert "On Magic Formula tyres" in text
    share = 100 * got.cases[-1].flagged_work_share  # the duty optimum's one route and load case
    assert (f"changes the objective by {got.saving_magic_formula_percent:+.2f} %" in text
            and f"; {share:.1f} % of the friction work" in text)
