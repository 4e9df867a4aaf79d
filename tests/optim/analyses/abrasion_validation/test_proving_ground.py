"""The proving-ground friction work by hand on one sector of each kind (straight at constant speed, bend,
banked bend at its balance speed, acceleration, braking), the sectors made drivable, the log-least-squares
fit against numpy, and the LEON-T validation study end to end."""
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from models.proving_ground import Car, point_work
from models.vehicle import GRAVITY
from optim import StudyError
from optim.analyses.abrasion_validation._proving_ground import Manoeuvre, Sector, fit_log, lap_work, sector_pieces
from optim.pipeline import load_study, run

ROOT = Path(__file__).resolve().parents[4]
STUDY = ROOT / "studies" / "validation" / "leon_t_idiada.yaml"


class ConstantTyre:
    """A tyre of one cornering stiffness at every load (hand calculations)."""

    def __init__(self, c):
        self.c = c

    def cornering_stiffness(self, fz):
        return self.c + 0 * fz


C = 80_000.0
CAR = Car(mass=1600.0, wheelbase=2.7, front_share=0.6, cg_height=0.6, track=1.5, tyre_front=ConstantTyre(C),
          tyre_rear=ConstantTyre(C), slip_stiffness_per_load=20.0, drag_area=0.9, air_density=1.2,
          rolling_resistance=0.01, rotating_fraction=0.1, brake_front=0.7)


def work(car, **kw):
    args = {"speed": 20.0, "accel": 0.0, "curvature": 0.0, "bank": 0.0, "grade": 0.0, **kw}
    out = point_work(car, *args.values())
    return np.array(out["lateral"]).ravel(), np.array(out["longitudinal"]).ravel()


def one_sector_lap(car, sector, manoeuvres):
    pieces, _ = sector_pieces(sector, manoeuvres, 4.0)
    return lap_work(car, pieces, 50)


def test_straight_at_constant_speed_by_hand():
    """Drag and rolling resistance on the driven front wheels only: each (F/2)^2 / (k_x F_z)."""
    v, m, g = 25.0, CAR.mass, GRAVITY
    force = 0.5 * 1.2 * 0.9 * v**2 + 0.01 * m * g
    fz = m * g * 0.6 / 2
    lap = one_sector_lap(CAR, Sector("t", "S1", 1000.0, 0.0, 0.0, 0.0, 0.0), [Manoeuvre("S1", "Constant", 1, v, v, 0.0)])
    np.testing.assert_allclose(lap["longitudinal"], [1000 * (force / 2) ** 2 / (20.0 * fz)] * 2 + [0, 0], rtol=1e-12)
    np.testing.assert_allclose(lap["lateral"], 0.0, atol=1e-12)
    np.testing.assert_allclose(lap["traction"], lap["longitudinal"], rtol=1e-12)
    np.testing.assert_allclose(lap["braking"], 0.0, atol=1e-12)
    assert lap["length"] == pytest.approx(1000.0)


def test_bend_at_constant_speed_by_hand():
    """F_y = m V^2/R shared 60:40, both wheels of an axle at alpha = F_y,i / (2 C): each wheel C alpha^2."""
    v, R, m = 15.0, 100.0, CAR.mass
    lap = one_sector_lap(CAR, Sector("t", "B1", R * math.pi / 2, R, math.pi / 2, 0.0, 0.0),
                         [Manoeuvre("B1", "Constant", 1, v, v, 0.0)])
    fy = m * v**2 / R
    per_wheel = [C * (0.6 * fy / (2 * C)) ** 2] * 2 + [C * (0.4 * fy / (2 * C)) ** 2] * 2
    np.testing.assert_allclose(lap["lateral"], np.array(per_wheel) * R * math.pi / 2, rtol=1e-12)


def test_banked_bend_at_its_balance_speed_needs_no_lateral_force():
    bank = math.atan(0.04)
    R = 470.0
    v = math.sqrt(GRAVITY * math.tan(bank) * R)
    lat, _ = work(CAR, speed=v, curvature=1 / R, bank=bank)
    np.testing.assert_allclose(lat, 0.0, atol=1e-20)
    lat_flat, _ = work(CAR, speed=v, curvature=1 / R)
    assert lat_flat.min() > 0


def test_acceleration_sector_by_hand():
    """No drag: F = m (1 + r) a + c_rr m g on the front wheels, whose load drops by m a h / L."""
    car = Car(**{**CAR.__dict__, "drag_area": 0.0})
    m, g, a, v0, v1 = car.mass, GRAVITY, 1.5, 10.0, 20.0
    force = m * 1.1 * a + 0.01 * m * g
    fz = (m * g * 0.6 - m * a * 0.6 / 2.7) / 2
    length = (v1**2 - v0**2) / (2 * a)
    lap = one_sector_lap(car, Sector("t", "A1", length, 0.0, 0.0, 0.0, 0.0), [Manoeuvre("A1", "Acceleration", 1, v0, v1, a)])
    np.testing.assert_allclose(lap["longitudinal"][:2], length * (force / 2) ** 2 / (20.0 * fz), rtol=1e-12)
    np.testing.assert_allclose(lap["longitudinal"][2:], 0.0, atol=1e-12)


def test_braking_shares_the_force_front_and_rear():
    car = Car(**{**CAR.__dict__, "drag_area": 0.0, "rolling_resistance": 0.0})
    m, g, a = car.mass, GRAVITY, -3.0
    _, lon = work(car, accel=a)
    force = m * 1.1 * a
    front, rear = (m * g * 0.6 - m * a * 0.6 / 2.7) / 2, (m * g * 0.4 + m * a * 0.6 / 2.7) / 2
    np.testing.assert_allclose(lon, [(0.7 * force / 2) ** 2 / (20 * front)] * 2 + [(0.3 * force / 2) ** 2 / (20 * rear)] * 2,
                               rtol=1e-12)
    out = point_work(car, 20.0, a, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(np.array(out["braking"]).ravel(), lon, rtol=1e-12)
    np.testing.assert_allclose(np.array(out["traction"]).ravel(), 0.0, atol=1e-12)


def test_a_turnover_is_widened_to_the_lateral_limit_keeping_its_heading():
    sector = Sector("t", "T", 3.6, 5.85, math.radians(35), 0.0, 0.0)
    pieces, note = sector_pieces(sector, [Manoeuvre("T", "Constant", 1, 40 / 3.6, 40 / 3.6, 0.0)], 4.0)
    R = (40 / 3.6) ** 2 / 4.0
    assert note["widened"]["radius"] == pytest.approx(R)
    assert sum(p.length for p in pieces) == pytest.approx(R * math.radians(35))
    assert pieces[0].curvature == pytest.approx(1 / R)
    assert note["widened"]["asked"] == pytest.approx((40 / 3.6) ** 2 / 5.85)


def test_repeated_manoeuvres_share_the_sector():
    """Five decelerations 16.7 -> 13.9 m/s at 1 m/s^2, five accelerations back, the rest held: 2253 m in all."""
    v, u = 60 / 3.6, 50 / 3.6
    ms = [Manoeuvre("S", "Deceleration", 5, v, u, 1.0), Manoeuvre("S", "Acceleration", 5, u, v, 1.0),
          Manoeuvre("S", "Constant", 5, v, v, 0.0)]
    pieces, note = sector_pieces(Sector("t", "S", 2253.0, 0.0, 0.0, 0.0, 0.0), ms, 4.0)
    ramp = (v**2 - u**2) / 2
    assert not note
    assert len(pieces) == 15 and sum(p.length for p in pieces) == pytest.approx(2253.0)
    assert [p.length for p in pieces if p.accel == 0][0] == pytest.approx((2253.0 - 10 * ramp) / 5)


def test_log_least_squares_fit_against_numpy():
    rng = np.random.default_rng(3)
    w = rng.uniform(1, 10, 6)
    m = 4.0 * w * np.exp(rng.normal(0, 0.3, 6))
    # ln m = ln k + ln w: one unknown, solved by numpy's least squares
    (ln_k,), *_ = np.linalg.lstsq(np.ones((6, 1)), np.log(m) - np.log(w), rcond=None)
    assert fit_log(m, w) == pytest.approx(math.exp(ln_k), rel=1e-12)


def test_validation_study_runs_and_fits_one_coefficient(tmp_path):
    out = run(STUDY, out=tmp_path / "run", figures=False)
    res = json.loads(out.results_json.read_text())["abrasion_validation"]
    measured = [x for r in res["tests"] for x in r["measured_mg_per_km"]]
    work = [a + b for r in res["tests"] for a, b in zip(r["lateral_kJ_per_km"], r["longitudinal_kJ_per_km"])]
    assert res["coefficient_mg_per_kJ"] == pytest.approx(fit_log(measured, work), rel=1e-12)
    means = {r["test"]: r["measured_total"] for r in res["tests"]}
    assert means == pytest.approx({"rural": 359.6, "motorway": 544.5, "urban": 1502.7}, abs=0.1)  # the data's README
    ratios = {r["test"]: r["measured_ratio"] for r in res["tests"]}
    assert ratios == pytest.approx({"rural": 2.16, "motorway": 2.98, "urban": 5.90}, abs=0.01)
    lines = out.report.read_text().splitlines()
    assert lines[2].startswith("## Validation against measured abrasion")
    # what docs/validation.md says of it
    rows = {r["test"]: r for r in res["tests"]}
    assert res["coefficient_mg_per_kJ"] == pytest.approx(39.2, abs=0.1)
    assert not res["goal_met"]
    assert abs(rows["motorway"]["ratio_error_percent"]) < 25
    assert rows["rural"]["ratio_error_percent"] > 100 and rows["urban"]["ratio_error_percent"] < -55
    assert rows["urban"]["error_percent"][0] < -55 and abs(rows["urban"]["error_percent"][1]) < 25
    assert rows["urban"]["predicted_ratio"] == pytest.approx(2.3, abs=0.1)
    assert all(lr["coefficient_mg_per_kJ"] == pytest.approx(38.5, rel=0.1) for lr in res["sensitivity"])
    assert rows["rural"]["error_percent"][1] < -25
    cross = {c["fitted_on"]: c for c in res["cross_validation"]}
    assert cross["rural"]["total_error_percent"]["motorway"] > 150 and cross["urban"]["total_error_percent"]["motorway"] > 150


def test_bad_data_names_file_line_and_column(tmp_path):
    shutil.copytree(STUDY.parent, tmp_path / "validation")
    data = tmp_path / "validation" / "leon-t-idiada" / "sectors.csv"
    lines = data.read_text().splitlines()
    lines[1] = lines[1].replace(",2253,", ",-2253,", 1)
    data.write_text("\n".join(lines) + "\n")
    with pytest.raises(StudyError) as exc:
        load_study(tmp_path / "validation" / "leon_t_idiada.yaml")
    assert any("sectors.csv:2" in m and "Distance (m)" in m and "positive" in m for m in exc.value.messages), exc.value.messages


def test_the_vehicle_mass_is_an_ordinary_study_parameter(tmp_path):
    """Another mass (or tyre) runs the same way: the two-axle preset's loads follow from statics."""
    import yaml

    from optim.analyses.abrasion_validation._engine import car_of
    from optim.analyses.abrasion_validation._proving_ground import read

    data = yaml.safe_load(STUDY.read_text())
    data["vehicle"]["mass"] = 1900.0
    shutil.copytree(STUDY.parent / "leon-t-idiada", tmp_path / "leon-t-idiada")
    path = tmp_path / "heavier.yaml"
    path.write_text(yaml.safe_dump(data))
    st = load_study(path)
    car = car_of(st, read(tmp_path / "leon-t-idiada"))
    assert car.mass == 1900.0 and car.front_share == pytest.approx(0.60, abs=1e-12)
