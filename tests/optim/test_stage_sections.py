"""Each stage returns a typed section: its ``to_dict()`` is exactly what results.json holds for that
stage, ``from_dict`` reads the file's section back to the same object, and the report reads the typed
fields. One run of a study with every typed stage, shared by the tests; its figures are placeholders
(tests/optim/placeholder_figures.py): the page's interactive figures are drawn from results.json, what the PNGs
show is checked in tests/optim/reporting/."""
import json

import pytest
import yaml

from optim import run
from optim.results import CompareRow, ConstraintRow, Handling, ObjectiveSpec, SolveResult
from optim.runtime._output import _clean
from optim.solvers import ActiveBound, ActiveConstraint, OptimizeResult
from optim.stages import _bound as bound
from optim.stages import _pareto as pareto
from optim.stages import _search as search
from optim.stages import _sensitivity as sensitivity
from optim.stages import _sweep as sweep
from optim.stages import _transient as transient
from optim.stages import section_type
from tests.optim.placeholder_figures import PNG, placeholder_figures

STUDY = {
    "study": "sections",
    "vehicle": {"preset": "heavy_passenger_vehicle"},
    "maneuver": {"kind": "fixed_path", "radius": 100.0, "steer_deg": 1.0, "speeds_kmh": [20, 50, 80]},
    "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]},
                             {"name": "steer", "axle": "rear2", "bounds": [-0.3, 0.1]}]},
    "objective": {"measure": "max_axle"},
    "bound": {},
    "pareto": {"handling": "understeer_gradient_change", "trials": 16},
    "sensitivity": {"one_at_a_time": [-10, 10], "sobol": {"samples": 32, "num_resamples": 10,
                                                                "bounds": {"steer[rear2]": [-0.05, 0.05]}}},
    "transient": {"speeds_kmh": [40], "duration": 4.0, "points": 21},
    "search": {"trials": 6, "multistart": 2, "polish": 1, "grid_points": 11},  # a grid, not the default 201 x 201
    "sweep": {"method": "sobol", "points": 32, "best": 3},
}
TYPED = [bound, pareto, search, sensitivity, sweep, transient]


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sections")
    (folder / "s.yaml").write_text(yaml.safe_dump(STUDY))
    with placeholder_figures():
        result = run(folder / "s.yaml", folder / "out", workers=0)
    return result, json.loads(result.results_json.read_text())


def _as_json(value):
    return json.loads(json.dumps(_clean(value)))


def assert_section_is_results_json(result, res: dict, stage) -> None:
    """The stage's typed section of ``result`` is its section of results.json ``res``, and reads back from it."""
    data = result.stages[stage.KEY].data
    assert isinstance(data, stage.SECTION) and section_type(stage.KEY) is stage.SECTION
    d = data.to_dict()
    assert list(d) == list(res[stage.KEY])  # the same keys, in the same order
    assert _as_json(d) == res[stage.KEY]  # and the same values
    back = stage.SECTION.from_dict(res[stage.KEY])  # the file's section read back, nested results typed
    assert _as_json(back.to_dict()) == res[stage.KEY]
    assert type(back) is type(data)


@pytest.mark.parametrize("stage", TYPED, ids=lambda s: s.KEY)
def test_the_typed_section_is_the_results_json_section(done, stage):
    assert_section_is_results_json(*done, stage)


def test_from_dict_refuses_a_key_it_does_not_know(done):
    with pytest.raises(ValueError, match="no field"):
        bound.SECTION.from_dict({**done[1]["bound"], "gap_percentage": 1.0})


def test_the_typed_fields_name_what_results_json_holds(done):
    result, res = done
    st = result.stages
    b = st["bound"].data
    assert b.bound == res["bound"]["bound"] and b.solution.steer_ratio == res["bound"]["solution"]["steer_ratio"]
    assert b.gap == pytest.approx(res["optimum"]["objective"] - b.bound, rel=1e-12)
    p = st["pareto"].data
    assert p.n_trials == 16 == len(p.trials) and p.optimum is not None
    assert [f.number for f in p.front] == [f["number"] for f in res["pareto"]["front"]]
    s = st["sensitivity"].data
    assert s.max_axle.axle == res["sensitivity"]["max_axle"]["axle"]  # max_axle: the axle that sets it
    assert s.sobol.indices["objective"].ST == res["sensitivity"]["sobol"]["indices"]["objective"]["ST"]
    assert [p.label for p in s.parameters] == s.local.parameters
    t = st["transient"].data
    assert [r.speed for r in t.runs] == pytest.approx([40 / 3.6]) and t.checks == [] and t.verdict == ""
    sr = st["search"].data
    assert sr.trial_counts.complete == 6 and sr.agreement.agree == res["search"]["agreement"]["agree"]
    assert sr.best.design == res["search"]["best"]["design"] and len(sr.multistart) == 2
    assert all(r.trial is not None for r in sr.polish) and all(r.trial is None for r in sr.multistart)
    assert sr.resume.resumed is False and sr.sample is None  # two variables: a dense grid, no sample
    assert sr.grid.variables == ["steer[front2]", "steer[rear2]"] and sr.grid.best.objective == res["search"]["grid"]["best"]["objective"]
    sw = st["sweep"].data
    assert sw.n_designs == 32 and len(sw.best) == 3 and sw.best[0].objective == res["sweep"]["best"][0]["objective"]


def test_the_core_result_is_the_results_json_core_and_reads_back_typed(done):
    result, res = done
    core = result.core.to_dict()
    assert list(core) == [k for k in res if k in core]  # the same keys, in the file's order
    assert _as_json(core) == {k: res[k] for k in core}
    back = SolveResult.from_dict({k: res[k] for k in core})
    assert _as_json(back.to_dict()) == {k: res[k] for k in core}
    opt = back.optimum
    assert isinstance(opt.solver, OptimizeResult) and isinstance(back.baseline.handling, Handling)
    assert isinstance(back.objective_spec, ObjectiveSpec) and back.objective_spec.measure == "max_axle"
    assert all(isinstance(c, ConstraintRow) for c in back.constraints or [])
    assert all(isinstance(r, CompareRow) for r in back.compare or [])
    assert back.baseline.handling.understeer_gradient == res["baseline"]["handling"]["understeer_gradient"]
    assert [a.to_dict() for a in opt.solver.active_constraints] == res["optimum"]["solver"]["active_constraints"]
    assert all(isinstance(a, ActiveBound) for a in opt.solver.active_bounds)


def test_active_bounds_and_constraints_are_records_named_as_in_results_json(done):
    result, res = done
    runs = result.stages["search"].data.multistart + result.stages["search"].data.polish
    # max_axle: the worst axles' epigraph rows are active at an IPOPT optimum (constraint, axle, value)
    epigraph = [a for r in runs for a in r.active_constraints if a.constraint == "max_axle_epigraph"]
    assert epigraph and all(isinstance(a, ActiveConstraint) and a.axle in result.core.vehicle.axle_names for a in epigraph)
    stored = [a for r in res["search"]["multistart"] + res["search"]["polish"] for a in r["active_constraints"]
              if a["constraint"] == "max_axle_epigraph"]
    assert [list(a) for a in stored] == [["constraint", "axle", "value"]] * len(stored)
    bound_row = ActiveConstraint("understeer_gradient", element=0, side="upper", bound=1e-3, value=1e-3)
    assert list(bound_row.to_dict()) == ["constraint", "element", "side", "bound", "value"]
    assert ActiveConstraint.from_dict(bound_row.to_dict()) == bound_row
    on = ActiveBound("steer[front2]", "lower", 0.3)
    assert on.to_dict() == {"variable": "steer[front2]", "side": "lower", "bound": 0.3} and ActiveBound.from_dict(on.to_dict()) == on


def test_the_pages_are_built_from_the_typed_sections(done):
    result, _ = done
    html = (result.out / "report.html").read_text()
    for name in ("fig-bound_steer_relation", "fig-pareto_front", "fig-sensitivity_sobol", "fig-transient", "fig-search"):
        assert name in html
        assert result.figures[name[4:] + ".png"].read_bytes() == PNG  # the twin PNG, drawn as a placeholder


def test_the_route_sections_are_typed(tmp_path):
    from optim.stages._route import RouteDutyCycle, RouteEntry

    study = {"study": "route_sections", "vehicle": {"preset": "heavy_passenger_vehicle"},
             "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [60.0]},
             "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
             "route": {"routes": [{"name": "bends", "segments": [{"length": 100.0, "radius": 40.0, "speed_kmh": 25.0},
                                                                 {"length": 100.0, "straight": True, "speed_kmh": 50.0}]}]}}
    result = run(study, tmp_path / "out", figures=False)
    res = json.loads(result.results_json.read_text())
    stage = result.stages["route"]
    assert all(isinstance(e, RouteEntry) for e in stage.data) and section_type("route") is RouteEntry
    assert _as_json(stage.section()) == res["route"] and [list(e.to_dict()) for e in stage.data] == [list(e) for e in res["route"]]
    duty = stage.sections["route_duty_cycle"]
    assert isinstance(duty, RouteDutyCycle) and list(duty.to_dict()) == list(res["route_duty_cycle"])
    assert _as_json(duty.to_dict()) == res["route_duty_cycle"]
    assert _as_json(RouteDutyCycle.from_dict(res["route_duty_cycle"]).to_dict()) == res["route_duty_cycle"]
    assert stage.data[0].route == "bends" and stage.data[0].distance == res["route"][0]["distance"]
    assert duty.scan.variable == "steer[front2]" and duty.designs.to_dict() == res["route_duty_cycle"]["designs"]
    from optim.routes._sections import DutyLife, RouteSummary

    assert isinstance(duty.duty_cycle_life.baseline, DutyLife) and isinstance(duty.routes[0], RouteSummary)
    assert duty.objective.baseline == res["route_duty_cycle"]["objective"]["baseline"]
    assert stage.data[0].axles[0].name == res["route"][0]["axles"][0]["name"]
