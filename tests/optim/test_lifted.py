"""Lifted axles: no load, no force, no wear; the statics solved on the axles that touch the road."""
import numpy as np
import pytest

from models.vehicle import GRAVITY
from optim import StudyError
from optim.pipeline import load_study, solve

CIRCLE = {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [20, 60, 100]}
X = {"front": 2.0993, "drive": -1.8007, "tag": -3.1507}


def six_by_two(lifted=None, mass=11000.0):
    overrides = {"front": {"x": X["front"], "load": 54936.0}, "drive": {"x": X["drive"], "load": 38259.0},
                 "tag": {"x": X["tag"], "load": 14715.0}}
    for name in lifted or ():
        overrides[name]["lifted"] = True
    return {"study": "lift", "vehicle": {"preset": "nordic_6x2_tag", "mass": mass, "yaw_inertia": 1.4e5, "cg_height": 1.1,
                                         "axle_overrides": overrides}, "maneuver": CIRCLE}


def test_lifted_tag_gives_the_statics_of_the_two_axle_vehicle():
    """Front and drive carry M g by the lever rule: F_front = M g b / L, F_drive = M g a / L."""
    st = load_study(six_by_two(["tag"]))
    assert st.vehicle.axle_names == ["front", "drive"] and st.vehicle.lifted == ("tag",)
    a, b = X["front"], -X["drive"]
    weight = 11000.0 * GRAVITY
    np.testing.assert_allclose([ax.load for ax in st.vehicle.axles], [weight * b / (a + b), weight * a / (a + b)], rtol=1e-12)


def test_lifted_tag_wears_like_the_vehicle_without_it():
    """The same study on a two-axle vehicle given directly (front and drive at the lever-rule loads): same wear."""
    # the preset defaults to exact kinematics, a vehicle given axle by axle to small-angle: both pinned alike
    data = six_by_two(["tag"])
    data["vehicle"]["kinematics"] = "exact"
    lifted = solve(data)
    st = load_study(data)
    axles = [{"name": a.name, "x": a.x, "steer": a.steer, "tyres": a.tyres, "track_width": a.track_width,
              "tyre": {"file": "models/tyres/data/truck_315_80R22_5.tir"}} for a in st.vehicle.axles]
    plain = solve({"study": "plain", "vehicle": {"mass": 11000.0, "yaw_inertia": 1.4e5, "cg_height": 1.1, "axles": axles,
                                                "tyre_model": "linear", "kinematics": "exact"},
                   "maneuver": CIRCLE})
    np.testing.assert_allclose([a.load for a in plain.vehicle.axles], [a.load for a in lifted.vehicle.axles], rtol=1e-12)
    np.testing.assert_allclose(lifted.baseline.wear, plain.baseline.wear, rtol=1e-9)


def test_three_axles_left_share_the_load_by_the_nearest_loads_rule():
    """Four axles, rear2 lifted: the loads nearest the others' own (relative) under both balances, solved here."""
    st = load_study({"study": "lift4", "vehicle": {"preset": "heavy_passenger_vehicle_unequal",
                                                   "axle_overrides": {"rear2": {"lifted": True}}}, "maneuver": CIRCLE})
    from models.presets import heavy_passenger_vehicle_unequal

    base = heavy_passenger_vehicle_unequal()
    x = np.array([a.x for a in base.axles[:3]])
    f0 = np.array([a.load for a in base.axles[:3]])
    # minimise sum((f - f0)/f0)^2 s.t. sum f = M g, sum x f = 0: KKT with W = diag(1/f0^2)
    E = np.vstack([np.ones(3), x])
    K = np.block([[2 * np.diag(1 / f0**2), E.T], [E, np.zeros((2, 2))]])
    f = np.linalg.solve(K, np.concatenate([2 / f0, [base.mass * GRAVITY, 0.0]]))[:3]
    np.testing.assert_allclose([a.load for a in st.vehicle.axles], f, rtol=1e-9)


@pytest.mark.parametrize("lifted, message", [
    (["front", "drive", "tag"], "leaves 0 axles on the road"),
    (["drive", "tag"], "leaves 1 axle on the road"),
    (["front"], "CG outside the axles on the road"),
])
def test_lifting_too_much_is_refused(lifted, message):
    with pytest.raises(StudyError) as exc:
        load_study(six_by_two(lifted))
    assert any("vehicle.axle_overrides" in m and message in m for m in exc.value.messages), exc.value.messages


def test_load_case_with_the_tag_lifted(tmp_path):
    """A route load case with lifted: [tag]: the tag carries nothing and wears nothing, front and drive carry M g
    by the lever rule, and their friction work is that of the vehicle without the tag."""
    import json

    import casadi as ca

    from models.presets import nordic_6x2_tag
    from models.route import param_args, stations_function
    from optim.pipeline import run
    from optim.routes import _loadcases as loadcases
    from optim.routes._spec import RouteBlockSpec

    route = {"routes": [{"name": "r", "step": 10.0, "segments": [
        {"length": 300, "straight": True, "speed_kmh": 50}, {"length": 150, "radius": 120, "speed_kmh": 40}]}],
        "load_cases": [{"name": "laden", "share": 0.5}, {"name": "tag_up", "share": 0.5, "lifted": ["tag"]}],
        "optimise": False, "global_check": 0, "compare_circle": False}
    base = nordic_6x2_tag()
    cases, errors = loadcases.resolve(RouteBlockSpec.model_validate(route), base)
    assert not errors
    up = cases[1].vehicle
    a, b = up.axles[0].x, -up.axles[1].x
    weight = base.mass * GRAVITY
    np.testing.assert_allclose([ax.load for ax in up.axles], [weight * b / (a + b), weight * a / (a + b), 0.0], rtol=1e-12)
    assert up.axles[2].cornering_stiffness == 0
    # the reference below is the small-angle closed form: the run pins it (the preset defaults to exact, on the roll model)
    out = run({"study": "tagcase", "vehicle": {"preset": "nordic_6x2_tag", "kinematics": "small_angle"}, "maneuver": CIRCLE,
               "route": route},
              out=tmp_path / "run", figures=False)
    entries = {e["load_case"]: e for e in json.loads(out.results_json.read_text())["route"]}
    tag = entries["tag_up"]["axles"][2]
    assert tag["friction_work"] == 0 and tag["wear"] == 0 and tag["tread_life_km"] is None
    # front and drive against the same stations on the two-axle vehicle (the case's numbers without the tag)
    two = up.params()
    keep = [0, 1]
    sub = type(two)(**{k: (getattr(two, k)[keep] if getattr(two, k).shape[0] == 3 else getattr(two, k))
                       for k in ("x", "cornering_stiffness", "steer", "load", "mass", "yaw_inertia", "reference_load")})
    from optim.routes import build
    from optim.routes._spec import ProfileSpec, RouteSpec

    r = build(RouteSpec.model_validate(route["routes"][0]), ProfileSpec(), tmp_path)
    f = stations_function(2, r.n)
    cx = ca.DM([17.7 * up.axles[0].load, 17.7 * up.axles[1].load])
    res = dict(zip(f.name_out(), f(*param_args(sub, cx, ca.DM([0.0, 1.0]), ca.DM([0.5, 0.5]), 0.0), r.curvature[None],
                                   r.speed[None], r.acceleration[None], r.crossfall[None], r.grade[None])))
    lateral = np.array(res["lateral_work"]) @ r.ds
    np.testing.assert_allclose([ax["lateral_friction_work"] for ax in entries["tag_up"]["axles"][:2]], lateral, rtol=1e-9)


@pytest.mark.parametrize("lifted, message", [(["front", "drive", "tag"], "leaves 0 axle(s)"), (["front"], "CG outside"),
                                             (["trailer"], "no axle trailer")])
def test_load_case_lifting_too_much_is_refused(lifted, message):
    data = {"study": "x", "vehicle": {"preset": "nordic_6x2_tag"}, "maneuver": CIRCLE,
            "route": {"routes": [{"name": "r", "segments": [{"length": 100, "radius": 100, "speed_kmh": 30}]}],
                      "load_cases": [{"name": "up", "lifted": lifted}]}}
    with pytest.raises(StudyError) as exc:
        load_study(data)
    assert any("route.load_cases[0]" in m and message in m for m in exc.value.messages), exc.value.messages


@pytest.mark.parametrize("load_transfer", ["roll", "rigid"])
def test_load_case_with_the_tag_lifted_on_the_exact_kinematics(tmp_path, load_transfer):
    """Exact kinematics (Newton-solved stations) with the tag lifted in a load case: the route's friction work per
    axle is that of the two-axle vehicle without the tag (the tag carries no force, no roll moment), and finite."""
    import casadi as ca

    from models.vehicle import lift_axles
    from optim.routes import _duty as duty
    from optim.routes import _loadcases as loadcases
    from optim.routes import build
    from optim.routes._spec import ProfileSpec, RouteSpec

    route = {"routes": [{"name": "r", "step": 10.0, "segments": [
        {"length": 300, "straight": True, "speed_kmh": 50}, {"length": 150, "radius": 120, "speed_kmh": 40}]}],
        "load_cases": [{"name": "tag_up", "share": 1.0, "lifted": ["tag"]}]}
    st = load_study({"study": "tagexact", "vehicle": {"preset": "nordic_6x2_tag", "kinematics": "exact",
                                                      "load_transfer": load_transfer}, "maneuver": CIRCLE, "route": route})
    block = st.block("route")
    cases, errors = loadcases.resolve(block, st.vehicle)
    assert not errors
    up = cases[0].vehicle
    assert up.kinematics == "exact" and (up.tyre_setup().roll is not None) == (load_transfer == "roll")
    r = build(RouteSpec.model_validate(route["routes"][0]), ProfileSpec(), tmp_path)
    two = lift_axles(up, ["tag"])
    got, want = (duty.route_totals(v, st.variables, r, duty.axle_data(block.longitudinal, v), ca.DM.zeros(0, 1))
                 for v in (up, two))
    for key in ("lateral_work", "longitudinal_work"):
        g, w = np.array(got[key]).ravel(), np.array(want[key]).ravel()
        assert np.all(np.isfinite(g)) and g[2] == 0
        np.testing.assert_allclose(g[:2], w, rtol=1e-9)
