"""Every entry of every registry keeps the rules it declares about itself.

Design-variable kinds (``optim.variables.KINDS``), maneuver kinds
(``models.maneuvers.KINDS``), constraint metrics (``optim.metrics.METRICS``) and
objective measures (``optim.objectives.MEASURES``): each test is parametrised
over all entries, so a new entry is checked the moment it is registered.
"""
import math
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
import yaml
from pydantic import ValidationError

from models.maneuvers import KINDS as MANEUVER_KINDS
from models.presets import heavy_passenger_vehicle, light_commercial_vehicle, truck_8x4_laden
from models.single_track import steady_state_path, steady_state_step
from models.turning import geometry_of
from models.vehicle import Body
from optim import StudyError
from optim.core._design import design_params, vehicle_at
from optim.metrics import METRICS
from optim.objectives import MEASURES
from optim.pipeline import load_study
from optim.schema import RANGES, ConstraintSpec, ManeuverSpec
from optim.study import Variable
from optim.variables import KINDS, TWO_TRACK_KINDS
from optim.variables import check as variable_rules

FOUR = heavy_passenger_vehicle()
TWO = light_commercial_vehicle()
# the two-track kinds (Ackermann fraction, twin spacing) act on the two-track model, twin spacing on a twin axle
TWIN = {"rear1": {"twin_spacing": 0.35}, "rear2": {"twin_spacing": 0.35}}
FOUR_TWO_TRACK = replace(FOUR, kinematics="exact", model="two_track",
                         axles=tuple(replace(a, twin_spacing=TWIN.get(a.name, {}).get("twin_spacing")) for a in FOUR.axles))


def vehicle_for(name):
    """(Vehicle, study vehicle block, axle) on which kind ``name`` applies."""
    if name in TWO_TRACK_KINDS:
        block = {"preset": "heavy_passenger_vehicle", "model": "two_track", "axle_overrides": TWIN}
        return FOUR_TWO_TRACK, block, "rear1" if name == "twin_spacing" else "front2"
    if needs_roll(KINDS[name]):
        return ROLL, "truck_8x4_laden", "front2"
    return FOUR, "heavy_passenger_vehicle", "front2"


ROLL = truck_8x4_laden()  # four axles with the static roll model: for the kinds and metrics that need it


def needs_roll(entry) -> bool:
    return getattr(entry, "NEEDS_ROLL", False)


def study_file(tmp_path, variable: dict, vehicle="heavy_passenger_vehicle") -> str:
    data = {
        "study": "registry",
        "vehicle": vehicle if isinstance(vehicle, dict) else {"preset": vehicle},
        "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [20, 60]},
        "design": {"variables": [variable]},
    }
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def errors_of(path) -> list[str]:
    try:
        load_study(path)
    except StudyError as exc:
        return exc.messages
    return []


def sensible_bounds(name, vehicle, axle=None):
    base = KINDS[name].baseline(vehicle, (axle or vehicle.axle_names[1]) if KINDS[name].NEEDS_AXLE else None)
    lo = RANGES[name][0] if name in RANGES else -math.inf
    return [0.5 * base, 1.5 * base] if base > 0 else [max(-0.2, lo), 0.2]


# ---------------------------------------------------------------- design variables
@pytest.mark.parametrize("name", sorted(KINDS))
def test_variable_kind_axle_rule_is_enforced(tmp_path, name):
    kind = KINDS[name]
    vehicle, block, axle = vehicle_for(name)
    bounds = sensible_bounds(name, vehicle, axle)
    with_axle = errors_of(study_file(tmp_path, {"name": name, "axle": axle, "bounds": bounds}, block))
    without = errors_of(study_file(tmp_path, {"name": name, "bounds": bounds}, block))
    if kind.NEEDS_AXLE:
        assert with_axle == [] and any("design.variables[0].axle" in m and "needs an axle" in m for m in without), without
    else:
        assert without == [] and any("design.variables[0].axle" in m and "takes no axle" in m for m in with_axle), with_axle


@pytest.mark.parametrize("name", sorted(KINDS))
def test_variable_kind_positivity_rule_is_enforced(tmp_path, name):
    kind = KINDS[name]
    vehicle, block, axle = vehicle_for(name)
    vehicle = ROLL if needs_roll(kind) else vehicle
    axle = axle if kind.NEEDS_AXLE else None
    rule = [m for where, m in variable_rules(name, axle, vehicle, lower=-0.5) if where == "bounds"]
    assert bool(rule) == kind.POSITIVE and all("must stay positive" in m for m in rule)
    # through a study file: refused at the variable (by this rule, or already by the schema's physical range)
    var = {"name": name, "bounds": [-0.5, 2.0]} | ({"axle": axle} if axle else {})
    msgs = errors_of(study_file(tmp_path, var, block))
    refused = kind.POSITIVE or RANGES[name][0] >= 0  # a quantity that is never negative (an Ackermann fraction)
    assert bool(msgs) == refused and all("design.variables[0]" in m for m in msgs), msgs


@pytest.mark.parametrize("name", sorted(KINDS))
def test_variable_kind_minimum_axles_is_enforced(tmp_path, name):
    kind = KINDS[name]
    var = {"name": name, "bounds": sensible_bounds(name, TWO)} | ({"axle": "front"} if kind.NEEDS_AXLE else {})
    msgs = errors_of(study_file(tmp_path, var, "light_commercial_vehicle"))
    too_few = [m for m in msgs if "or more axles" in m]
    assert bool(too_few) == (TWO.n_axles < kind.MIN_AXLES), msgs
    assert FOUR.n_axles >= kind.MIN_AXLES  # every kind applies to the 4-axle preset


@pytest.mark.parametrize("name", sorted(KINDS))
def test_variable_kind_baseline_reproduces_the_vehicle(name):
    """At its baseline value a variable leaves every axle as given (positions, tyres, steer, loads)."""
    vehicle, _, axle = vehicle_for(name)
    axle = axle if KINDS[name].NEEDS_AXLE else None
    var = Variable(name, axle, (-math.inf, math.inf))
    moved = vehicle_at(vehicle, [var], [KINDS[name].baseline(vehicle, axle)])
    for a, b in zip(vehicle.axles, moved.axles):
        for key in ("x", "cornering_stiffness", "steer", "load"):
            assert getattr(b, key) == pytest.approx(getattr(a, key), rel=1e-12, abs=1e-12), (name, key)


@pytest.mark.parametrize("name", sorted(KINDS))
def test_variable_kind_geometric_and_axle_parameter_are_what_it_moves(name):
    """GEOMETRIC kinds move axles and nothing else of the axle; AXLE_PARAMETER kinds set exactly that column."""
    kind = KINDS[name]
    vehicle, _, axle = vehicle_for(name)
    axle = axle if kind.NEEDS_AXLE else None
    base = kind.baseline(vehicle, axle)
    value = base * 1.1 if base else 0.1
    p0 = vehicle.params()
    p = design_params(vehicle, [Variable(name, axle, (-math.inf, math.inf))], ca.DM([value]))
    changed = {key for key in ("x", "cornering_stiffness", "steer")
               if not np.allclose(np.array(ca.evalf(getattr(p, key))).ravel(), np.array(getattr(p0, key)).ravel(), rtol=1e-12)}
    assert ("x" in changed) == kind.GEOMETRIC
    if kind.AXLE_PARAMETER:
        assert changed == {kind.AXLE_PARAMETER}
        assert float(ca.evalf(getattr(p, kind.AXLE_PARAMETER)[FOUR.index(axle)])) == pytest.approx(value)
    if getattr(kind, "COLUMN", None):  # a two-track kind sets its own column and nothing else
        assert not changed
        assert float(ca.evalf(getattr(p, kind.COLUMN)[vehicle.index(axle)])) == pytest.approx(value)
    if needs_roll(kind):  # the roll model's design column, as the numeric vehicle takes it
        assert not changed
        column, before = np.array(ca.evalf(p.roll_stiffness)).ravel(), np.array(vehicle.roll_setup().roll_stiffness)
        numeric = vehicle_at(vehicle, [Variable(name, axle, (-math.inf, math.inf))], [value]).roll_setup().roll_stiffness
        assert column == pytest.approx(np.array(numeric), rel=1e-12)
        if kind.NEEDS_AXLE:  # its axle's entry, nothing else
            assert column[vehicle.index(axle)] == pytest.approx(value) and np.sum(column != before) == 1
        else:  # a share of the total: the total held
            assert column.sum() == pytest.approx(before.sum(), rel=1e-12) and not np.allclose(column, before)
    assert kind.UNIT


# ---------------------------------------------------------------- maneuver kinds
@pytest.mark.parametrize("name", sorted(MANEUVER_KINDS))
def test_maneuver_kind_needs_its_own_study_key(name):
    kind = MANEUVER_KINDS[name]
    if kind.STATIONS:  # speeds and parameter from the study's route block: none of the speed kinds' keys
        ManeuverSpec.model_validate({"kind": name})
        with pytest.raises(ValidationError, match="from the route block's stations: remove speeds_kmh"):
            ManeuverSpec.model_validate({"kind": name, "speeds_kmh": [20.0]})
        return
    full = {"kind": name, "speeds_kmh": [20.0], "steer_deg": 1.0, "radius": 100.0}
    ManeuverSpec.model_validate(full)
    with pytest.raises(ValidationError, match=f"needs {kind.STUDY_KEY}"):
        ManeuverSpec.model_validate({k: v for k, v in full.items() if k != kind.STUDY_KEY})


@pytest.mark.parametrize("name", sorted(MANEUVER_KINDS))
def test_maneuver_kind_parameter_resolves_to_si_and_drives_the_steady_state(tmp_path, name):
    kind = MANEUVER_KINDS[name]
    path = tmp_path / "m.yaml"
    maneuver = {"kind": name, "speeds_kmh": [36.0], "steer_deg": 2.0, "radius": 150.0}
    route = None
    if kind.STATIONS:  # one 150 m circle segment at 36 km/h: its equivalent station is that circle
        maneuver = {"kind": name}
        route = {"routes": [{"name": "c", "segments": [{"length": 100.0, "radius": 150.0, "speed_kmh": 36.0}]}]}
    path.write_text(yaml.safe_dump({"study": "m", "vehicle": {"preset": "heavy_passenger_vehicle"}, "maneuver": maneuver,
                                    **({"route": route} if route else {})}))
    m = load_study(path).maneuver
    if kind.STATIONS:
        assert m.speeds[0] == pytest.approx(10.0, rel=1e-12)
        assert m.value == m.curvature and m.curvature[0] == pytest.approx(1 / 150.0, rel=1e-12)
    else:
        given = {"steer_deg": 2.0, "radius": 150.0}[kind.STUDY_KEY]
        assert m.value == getattr(m, kind.FIELD) == pytest.approx(kind.STUDY_SCALE * given)
    # the kind's steady state at its own parameter, against the single-track solutions written out here
    p, v = FOUR.params(), 10.0
    value = m.value[0] if kind.STATIONS else m.value
    delta, beta, omega = (float(ca.evalf(ca.DM(x))) for x in kind.steady_state(p, v, value))
    if kind.FIELD == "curvature":  # the fixed path of radius 1 / curvature
        assert omega == pytest.approx(v * value, rel=1e-12)
        d_path, b_path = (float(x) for x in steady_state_path(p, v, 1 / value)[:2])
        assert (delta, beta) == pytest.approx((d_path, b_path), rel=1e-10)
    elif kind.FIELD == "radius":
        assert omega == pytest.approx(v / m.radius, rel=1e-12)
        assert beta == pytest.approx(float(steady_state_path(p, v, m.radius)[1]), rel=1e-12)
    else:
        assert delta == pytest.approx(m.steer, rel=1e-12)
        assert (beta, omega) == pytest.approx([float(x) for x in steady_state_step(p, v, m.steer)], rel=1e-12)
    assert kind.UNIT in kind.describe(m.value) or kind.STUDY_KEY.endswith("_deg")
    assert kind.PARAMETER and kind.COMPARISON


# ---------------------------------------------------------------- constraint metrics
@pytest.mark.parametrize("name", sorted(METRICS))
def test_metric_speed_rule_is_enforced(name):
    metric = METRICS[name]
    ok, bad = ({"speed_kmh": 60.0}, {}) if metric.NEEDS_SPEED else ({}, {"speed_kmh": 60.0})
    ConstraintSpec.model_validate({"metric": name, "max_rel_change": 0.1, **ok})
    with pytest.raises(ValidationError, match="speed_kmh"):
        ConstraintSpec.model_validate({"metric": name, "max_rel_change": 0.1, **bad})


@pytest.mark.parametrize("name", sorted(METRICS))
def test_metric_value_is_finite_and_differentiable(name):
    metric = METRICS[name]
    d = ca.SX.sym("d")
    if needs_roll(metric):  # on the roll model's vehicle, through a design that moves the axle loads
        p = design_params(ROLL, [Variable("cg_shift", None, (-1, 1))], ca.vertcat(d))
        expr, at = metric.value(p, 60 / 3.6, ROLL), 0.05
    else:
        p = design_params(FOUR, [Variable("steer", "front2", (0, 1))], ca.vertcat(d))
        # a metric of the low-speed geometry is given the geometry the design does not move (a body here)
        geometry = (geometry_of(replace(FOUR, body=Body(12.0, 2.55, 2.5))),) if getattr(metric, "GEOMETRY", False) else ()
        expr, at = metric.value(p, 60 / 3.6, *geometry), 0.8
    f = ca.Function("m", [d], [expr, ca.jacobian(expr, d)])
    value, slope = (float(v) for v in f(at))
    h = 1e-6
    fd = (float(f(at + h)[0]) - float(f(at - h)[0])) / (2 * h)
    assert math.isfinite(value) and slope == pytest.approx(fd, rel=1e-5, abs=1e-12)
    assert metric.UNIT


# ---------------------------------------------------------------- objective measures
@pytest.mark.parametrize("name", sorted(MEASURES))
def test_measure_nlp_form_has_the_measure_as_its_optimum(name):
    """min f over the NLP's extra variables t with g >= 0 equals value(axle_wear), for random wear vectors."""
    measure = MEASURES[name]
    w = ca.SX.sym("w", 3)
    f, t, g = measure.nlp(w)
    rng = np.random.default_rng(0)
    for wear in rng.uniform(0.1, 2.0, (5, 3)):
        value = float(ca.Function("v", [w], [measure.value(w)])(wear))
        if t.numel() == 0:
            assert float(ca.Function("f", [w], [f])(wear)) == pytest.approx(value, rel=1e-12)
            continue
        solver = ca.nlpsol("s", "ipopt", {"x": t, "p": w, "f": f, "g": g}, {"print_time": False, "ipopt.print_level": 0})
        res = solver(x0=np.zeros(t.numel()), p=wear, lbg=0, ubg=np.inf)
        assert float(res["f"]) == pytest.approx(value, rel=1e-7)
