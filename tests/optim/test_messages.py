"""What a newcomer reads when something is off says what to do: a PyYAML-read exponent gets a hint,
a design value that crosses zero shows its signed change (not a per cent of a near-zero original),
constraint bounds are rounded, per-axle lists name their axles, an oversteering vehicle is flagged,
a missing route file names the folder searched, a point off the map gives the map's extent.

References: PyYAML's own reading of ``1.1e5``; the closed-form critical speed of a two-axle vehicle
sqrt((C0 C2 - C1^2) / (M C1)); hand-made inputs.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from optim import StudyError, load_study, solve
from optim.report import _change, build_report, solver_text
from optim.solvers import ActiveConstraint

SPEC = {"study": "msg", "vehicle": {"preset": "heavy_passenger_vehicle"},
        "maneuver": {"kind": "fixed_path", "radius": 150.0, "speeds_kmh": [30, 60]}}


def test_an_exponent_read_by_pyyaml_gets_a_hint():
    yaml = pytest.importorskip("yaml")
    radius = yaml.safe_load("radius: 1.1e5")["radius"]
    assert radius == "1.1e5"  # YAML 1.1: no sign in the exponent, so a string
    with pytest.raises(StudyError) as info:
        load_study({**SPEC, "maneuver": {**SPEC["maneuver"], "radius": radius}})
    (msg,) = info.value.messages
    assert msg.startswith("<dict>: maneuver.radius: ") and "PyYAML" in msg and "1.1e+5" in msg
    with pytest.raises(StudyError) as info:
        load_study({**SPEC, "maneuver": {**SPEC["maneuver"], "radius": "wide"}})
    assert "PyYAML" not in info.value.messages[0]  # only where the hint fits


@pytest.mark.parametrize("new, old, shown", [
    (1.0, 0.69365, "+44.16 %"),
    (0.302, -0.3462, "+0.6482"),  # a steer gain crossing zero: the signed change, not -187 %
    (0.25, 0.0, "+0.25"),
    (-0.2, -0.4, "-50.00 %"),
])
def test_a_design_change_is_a_per_cent_only_where_that_means_something(new, old, shown):
    assert _change(new, old) == shown


def test_constraint_bounds_in_a_report_are_rounded():
    sol = SimpleNamespace(name="ipopt", status="Solve_Succeeded", iterations=9, success=True, active_bounds=[],
                          active_constraints=[ActiveConstraint("understeer_gradient", side="upper",
                                                                   bound=0.0008417406430684656)])
    text = solver_text(SimpleNamespace(optimum=SimpleNamespace(solver=sol)))
    assert "understeer_gradient upper 0.0008417" in text and "0.00084174064" not in text


def test_per_axle_lists_name_their_axles():
    res = solve(SPEC)
    names = ["front1", "front2", "rear1", "rear2"]
    assert res.baseline.axles == names and res.to_dict()["baseline"]["axles"] == names
    wear = res.baseline.axle_wear_by_name()
    assert list(wear) == names and list(wear.values()) == res.baseline.axle_wear


def test_an_oversteering_vehicle_is_flagged():
    M, a, b, Cf, Cr = 1500.0, 1.6, 1.0, 90000.0, 60000.0  # C1 = Cf a - Cr b > 0: oversteer
    C0, C1, C2 = Cf + Cr, Cf * a - Cr * b, Cf * a * a + Cr * b * b
    v_crit = math.sqrt((C0 * C2 - C1 ** 2) / (M * C1))
    assert 15 < v_crit < 20  # 61 km/h: above every speed of the study
    spec = {"study": "oversteer", "vehicle": {"mass": M, "yaw_inertia": 2500.0, "axles": [
        {"name": "front", "x": a, "cornering_stiffness": Cf, "steer": 1.0},
        {"name": "rear", "x": -b, "cornering_stiffness": Cr}]},
        "maneuver": {"kind": "step_steer", "steer_deg": 0.5, "speeds_kmh": [20, 50]}}
    res = solve(spec)
    assert res.baseline.handling.critical_speed == pytest.approx(v_crit, rel=1e-9)
    report = build_report(res)
    assert f"**The vehicle oversteers**: the baseline's critical speed is {v_crit:.3g} m/s ({3.6 * v_crit:.0f} km/h)" in report
    assert "oversteers" not in build_report(solve(SPEC))  # the understeering preset is not flagged


def test_a_missing_route_file_names_the_folder_searched(tmp_path):
    from optim.routes import RouteError
    from optim.routes._csv_file import read_columns

    with pytest.raises(RouteError) as info:
        read_columns(tmp_path / "routes" / "roundabout.csv")
    assert f"no such file roundabout.csv in {tmp_path / 'routes'}" in str(info.value)


def test_a_point_off_the_map_gives_the_maps_extent():
    nx = pytest.importorskip("networkx")
    from pyproj import Transformer

    from optim.routes import RouteError
    from optim.routes._osm import _nearest_node

    graph = nx.MultiDiGraph()
    graph.add_node(1, x=24.90, y=60.15)
    graph.add_node(2, x=24.96, y=60.18)
    proj = Transformer.from_crs("EPSG:4326", "+proj=aeqd +lat_0=60.16 +lon_0=24.93 +datum=WGS84 +units=m", always_xy=True)
    assert _nearest_node(graph, proj, 60.1501, 24.9001, "osm.between.0") == 1
    with pytest.raises(RouteError) as info:
        _nearest_node(graph, proj, 61.0, 25.0, "osm.between.0")
    assert "the map's roads span lat 60.15000 to 60.18000, lon 24.90000 to 24.96000" in str(info.value)
