"""A CSV route's speeds through the speed profile: capped by the acceleration, braking and lateral limits
(the change stated), or used as given with a warning where they exceed them; negative speeds refused."""
import numpy as np
import pytest

from optim.routes import RouteError, build
from optim.routes._spec import ProfileSpec, RouteSpec

PROFILE = ProfileSpec(acceleration=0.8, braking=1.5, lateral_acceleration=2.0)


def csv_route(tmp_path, speeds_kmh, curve=False):
    x = np.linspace(0.0, 2000.0, len(speeds_kmh))
    y = 2000.0 - np.sqrt(np.maximum(2000.0**2 - (x - 1000.0) ** 2, 0.0)) if curve else 0.01 * np.sin(x / 100.0)
    rows = ["x,y,speed_kmh"] + [f"{a},{b},{v}" for a, b, v in zip(x, y, speeds_kmh)]
    (tmp_path / "r.csv").write_text("\n".join(rows) + "\n")


def step_speeds():
    return [25.0] * 50 + [50.0] * 51  # a step from 25 to 50 km/h halfway, over 2 km


def test_capped_by_default_within_the_profile_limits(tmp_path):
    csv_route(tmp_path, step_speeds())
    r = build(RouteSpec(name="r", csv={"file": "r.csv"}), PROFILE, tmp_path)
    assert r.acceleration.max() <= 0.8 * (1 + 1e-6) and r.acceleration.min() >= -1.5 * (1 + 1e-6)
    cap = r.info["speed_capping"]
    assert 0 < cap["stations_changed_share"] < 1
    # the ramp from 25 to 50 km/h at 0.8 m/s^2 takes (13.89^2 - 6.94^2) / 1.6 = 90 m: the speed there is lowered
    assert cap["largest_reduction_kmh"] > 10
    assert np.all(r.speed <= np.interp(r.s, np.linspace(0, r.s[-1], 101), np.array(step_speeds()) / 3.6) + 0.2)


def test_data_speeds_as_given_warn_where_they_exceed_the_limits(tmp_path):
    csv_route(tmp_path, step_speeds())
    r = build(RouteSpec(name="r", csv={"file": "r.csv"}, speeds="data"), PROFILE, tmp_path)
    warn = r.info["speed_warning"]
    assert warn["acceleration"]["largest"] > 0.8 and warn["acceleration"]["limit"] == 0.8
    assert r.acceleration.max() == pytest.approx(warn["acceleration"]["largest"])
    assert "speed_capping" not in r.info


def test_speeds_within_the_limits_are_not_changed(tmp_path):
    csv_route(tmp_path, [40.0] * 101)
    r = build(RouteSpec(name="r", csv={"file": "r.csv"}), PROFILE, tmp_path)
    assert "speed_capping" not in r.info or r.info["speed_capping"]["largest_reduction_kmh"] < 1e-6
    np.testing.assert_allclose(r.speed, 40.0 / 3.6, rtol=1e-9)


def test_negative_speeds_are_refused(tmp_path):
    speeds = [30.0] * 101
    speeds[17] = -5.0
    csv_route(tmp_path, speeds)
    with pytest.raises(RouteError) as exc:
        build(RouteSpec(name="r", csv={"file": "r.csv"}), PROFILE, tmp_path)
    assert "row 19" in exc.value.message and "negative speed_kmh" in exc.value.message
