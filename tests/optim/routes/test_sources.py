"""Route sources and load cases against hand calculations."""
import numpy as np
import pytest

from models.presets import heavy_passenger_vehicle
from models.vehicle import GRAVITY
from optim.routes import _loadcases as loadcases
from optim.routes import build
from optim.routes._spec import LoadCaseSpec, ProfileSpec, RouteBlockSpec, RouteSpec


def test_csv_lat_lon_with_time_gives_curvature_and_speed(tmp_path):
    """A 100 m radius circle in lat/lon near Helsinki, driven at 10 m/s (time column)."""
    lat0, lon0, radius = 60.17, 24.94, 100.0
    t = np.arange(0.0, 50.0, 0.5)
    theta = t * 10.0 / radius
    north, east = radius * np.sin(theta), radius * (1 - np.cos(theta))
    lat = lat0 + np.degrees(north / 6371008.8)
    lon = lon0 + np.degrees(east / (6371008.8 * np.cos(np.radians(lat0))))
    rows = "\n".join(f"{a:.9f},{b:.9f},{c:g}" for a, b, c in zip(lat, lon, t))
    (tmp_path / "p.csv").write_text("lat,lon,time\n" + rows + "\n")
    r = build(RouteSpec.model_validate({"name": "c", "csv": {"file": "p.csv"}}), ProfileSpec(), tmp_path)
    inner = (r.s > 30) & (r.s < r.distance - 30)
    assert np.abs(np.abs(r.curvature[inner]) * radius - 1).max() < 0.01
    assert np.abs(r.speed[inner] - 10.0).max() < 0.1
    assert r.distance == pytest.approx(10.0 * t[-1], rel=0.005)


def test_segment_stops_and_profile_speeds():
    spec = RouteSpec.model_validate({"name": "s", "speeds": "profile", "segments": [
        {"length": 500, "straight": True, "speed_kmh": 50, "stop": True},
        {"length": 24, "radius": 15, "speed_kmh": 20}, {"length": 500, "straight": True, "speed_kmh": 50}]})
    r = build(spec, ProfileSpec(lateral_acceleration=2.0), ".")
    end_first = np.searchsorted(r.s, 500.0) - 1
    assert r.speed[end_first] == 0.0 and r.speed[0] == 0.0 and r.speed[-1] == 0.0
    turn = (r.s > 500) & (r.s < 524)
    assert np.all(r.speed[turn] <= np.sqrt(2.0 * 15) + 1e-9)  # comfort limit in the 15 m turn
    assert r.acceleration.max() <= 1.0 + 1e-9


def test_payload_load_case_is_statics():
    base = heavy_passenger_vehicle()
    block = RouteBlockSpec.model_validate({"routes": [{"name": "a", "segments": [{"length": 1, "straight": True, "speed_kmh": 1}]}],
                                           "load_cases": [{"name": "p", "payload": {"mass": 4000.0, "x": -2.0, "yaw_inertia": 1000.0}}]})
    (case,), errors = loadcases.resolve(block, base)
    assert not errors
    v = case.vehicle
    x = np.array([a.x for a in v.axles])
    f = np.array([a.load for a in v.axles])
    assert v.mass == 30000.0
    assert f.sum() == pytest.approx(v.mass * GRAVITY, rel=1e-12)  # vertical
    assert x @ f == pytest.approx(0.0, abs=1e-6 * f.sum())  # pitch about the new CG
    x_cg = 4000.0 * -2.0 / 30000.0
    assert x[0] == pytest.approx(base.axles[0].x - x_cg)
    i_hand = base.yaw_inertia + base.mass * x_cg**2 + 4000.0 * (-2.0 - x_cg) ** 2 + 1000.0
    assert v.yaw_inertia == pytest.approx(i_hand)


def test_loads_that_do_not_weigh_the_mass_are_refused():
    block = RouteBlockSpec.model_validate({"routes": [{"name": "a", "segments": [{"length": 1, "straight": True, "speed_kmh": 1}]}],
                                           "load_cases": [LoadCaseSpec(name="x", loads=[1e4] * 4, mass=5000.0, yaw_inertia=1e5).model_dump()]})
    _, errors = loadcases.resolve(block, heavy_passenger_vehicle())
    assert errors and "loads sum to 40000 N but mass x g = 49050 N" in errors[0][1]
