"""Abrasion tests on a proving ground (the LEON-T tests at IDIADA, as RIVM's CSV export): the tracks,
the manoeuvres, the measured abrasion, and the friction work per km of each wheel that
``models.proving_ground`` gives for them.

A test (rural, motorway, urban) is a set of test sections; a section drives laps of one track;
a track is a sequence of sectors (straights and constant-radius bends, with crossfall and grade);
on each sector the manoeuvres (accelerate, hold, decelerate) are repeated a number of times per lap.
Each sector becomes pieces of constant acceleration:

- an acceleration or deceleration from its start to its end speed covers (v1^2 - v0^2) / (2 a);
- the constant-speed manoeuvres share what is left of the sector, each repeat alike;
- where the accelerations and decelerations do not fit in the sector, they are compressed to its length
  (a larger acceleration over the same speed change), and the report lists those sectors;
- a bend that asks more lateral acceleration than ``lateral_limit`` at its highest speed is widened to
  that limit, keeping its heading change: radius v^2 / limit, length radius x angle. The tabulated 3.6 m
  "turnover" sectors (35 deg on a 5.85 m radius) cannot be driven as given; the report shows how much
  the fitted coefficient depends on the limit.

Each piece is sampled at ``substeps`` points (midpoints in distance, v(s) = sqrt(v0^2 + 2 a s)) and
integrated; the test's work per km is the laps' work over the laps' distance (sections by their laps).
"""
from __future__ import annotations

import csv
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from models.proving_ground import WHEELS, Car, work_function

TestName = Literal["rural", "motorway", "urban"]
TESTS: tuple[TestName, ...] = ("rural", "motorway", "urban")
FILES = ("tests.csv", "sectors.csv", "maneuvers.csv", "vehicles.csv", "abrasion_mg_per_km.csv")


class DataError(ValueError):
    def __init__(self, file: str, line: int | None, message: str) -> None:
        self.file, self.line, self.message = file, line, message
        super().__init__(f"{file}{'' if line is None else f':{line}'}: {message}")


@dataclass(frozen=True)
class Sector:
    track: str
    name: str
    length: float  # m
    radius: float  # m, 0: straight
    angle: float  # rad, heading change of a bend
    bank: float  # rad
    grade: float  # rad


@dataclass(frozen=True)
class Manoeuvre:
    sector: str
    code: str  # Acceleration | Constant | Deceleration
    repeats: int
    start: float  # m/s
    end: float
    accel: float  # m/s^2 (acceleration or deceleration constant, > 0)


@dataclass(frozen=True)
class Section:
    name: str
    test: str
    track: str
    laps: int
    distance_km: float


@dataclass(frozen=True)
class Data:
    sections: tuple
    sectors: dict  # track -> list of Sector
    manoeuvres: dict  # (track, section) -> list of Manoeuvre
    drag_area: float  # c_d A [m^2]
    mass: float  # kg (the test vehicle's)
    measured: dict  # test -> {"front", "rear", "total"} mg/km (front, rear: per wheel)
    shifts: dict  # test -> number of values averaged per wheel position


def _rows(folder: Path, name: str) -> Iterator[tuple[int, dict[str, str]]]:
    path = folder / name
    if not path.is_file():
        raise DataError(name, None, "file not found")
    with path.open(newline="", encoding="utf-8-sig") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header is None:
            raise DataError(name, 1, "empty file")
        for i, row in enumerate(reader, 2):
            if row:
                yield i, dict(zip([h.strip() for h in header], [c.strip() for c in row]))


def _num(name: str, line: int, row: dict[str, str], key: str, positive: bool = False, nonneg: bool = False) -> float:
    try:
        value = float(row[key])
    except (KeyError, ValueError):
        raise DataError(name, line, f"{key}: '{row.get(key)}' is not a number") from None
    if not math.isfinite(value) or (positive and value <= 0) or (nonneg and value < 0):
        raise DataError(name, line, f"{key}: {value:g} must be {'positive' if positive else 'non-negative' if nonneg else 'finite'}")
    return value


def read(folder: Path) -> Data:
    """The CSV files of ``folder`` (RIVM's export of the LEON-T tests); ``DataError`` names file, line and column."""
    sections = []
    for line, r in _rows(folder, "tests.csv"):
        test = r.get("AbrasionTest", "").lower()
        if test in TESTS:
            sections.append(Section(r["Test section"], test, r["Track"], int(_num("tests.csv", line, r, "Number of laps", True)),
                                    _num("tests.csv", line, r, "Total distance (km)", True)))
    sectors: dict = {}
    for line, r in _rows(folder, "sectors.csv"):
        f = "sectors.csv"
        radius = _num(f, line, r, "Corner radius (m)", nonneg=True)
        sectors.setdefault(r["Track"], []).append(Sector(
            r["Track"], r["Sector number"], _num(f, line, r, "Distance (m)", True), radius,
            math.radians(_num(f, line, r, "Corner angle (degrees)", nonneg=True)),
            math.atan(_num(f, line, r, "Latitudinal slope (%)")),  # a fraction, although the header says %
            math.atan(_num(f, line, r, "Longitudinal slope (%)") / 100.0)))
    manoeuvres: dict = {}
    for line, r in _rows(folder, "maneuvers.csv"):
        f = "maneuvers.csv"
        code = r["Maneuver code"]
        if code not in ("Acceleration", "Constant", "Deceleration"):
            raise DataError(f, line, f"Maneuver code '{code}' is not Acceleration, Constant or Deceleration")
        start, end = _num(f, line, r, "Start speed (m/s)", nonneg=True), _num(f, line, r, "End speed (m/s)", nonneg=True)
        acc = _num(f, line, r, "Acceleration constant (m.s^-2)", nonneg=True)
        dec = _num(f, line, r, "Deceleration constant (m.s^-2)", nonneg=True)
        a = acc if code == "Acceleration" else dec if code == "Deceleration" else 0.0
        if code != "Constant" and (a <= 0 or (end - start) * (1 if code == "Acceleration" else -1) <= 0):
            raise DataError(f, line, f"{code} from {start:g} to {end:g} m/s at {a:g} m/s^2 is not one")
        manoeuvres.setdefault((r["Track"], r["Test section"]), []).append(
            Manoeuvre(r["Sector number"], code, int(_num(f, line, r, "Maneuver repeats", True)), start, end, a))
    vehicle = next(iter(_rows(folder, "vehicles.csv")))[1]
    drag = _num("vehicles.csv", 2, vehicle, "Aero_drag_coef (-)", True) * _num("vehicles.csv", 2, vehicle, "Surface_Area (m2)", True)
    mass = _num("vehicles.csv", 2, vehicle, "Mass (kg)", True)
    values: dict = {}
    for line, r in _rows(folder, "abrasion_mg_per_km.csv"):
        test, wheel = r["test"].lower(), r["wheel"]
        if test in TESTS and r["scenario"] == "Standard" and r["shift"].startswith("T") and wheel in ("Front", "Rear", "Total"):
            values.setdefault(test, {}).setdefault(wheel.lower(), []).append(_num("abrasion_mg_per_km.csv", line, r, "abrasion_mg_per_km", True))
    for s in sections:
        if s.track not in sectors:
            raise DataError("tests.csv", None, f"track '{s.track}' of section {s.name} has no sectors in sectors.csv")
        if (s.track, s.name) not in manoeuvres:
            raise DataError("maneuvers.csv", None, f"no manoeuvres for section {s.name} on {s.track}")
    measured = {t: {k: float(np.mean(v)) for k, v in w.items()} for t, w in values.items()}
    return Data(tuple(sections), sectors, manoeuvres, drag, mass, measured,
                {t: len(w.get("front", [])) for t, w in values.items()})


@dataclass(frozen=True)
class Piece:
    length: float  # m
    start: float  # m/s
    accel: float  # m/s^2, signed
    curvature: float  # 1/m
    bank: float
    grade: float


def sector_pieces(sector: Sector, manoeuvres: Sequence[Manoeuvre], lateral_limit: float) -> tuple[list[Piece], dict]:
    """The pieces of one sector in one section, and what was changed (widened, compressed)."""
    note = {}
    top = max(max(m.start, m.end) for m in manoeuvres)
    length, radius = sector.length, sector.radius
    if radius > 0 and top**2 / radius > lateral_limit:
        radius = top**2 / lateral_limit
        length = radius * sector.angle
        note["widened"] = {"radius": radius, "length": length, "asked": top**2 / sector.radius}
    varying = [(m, abs(m.end**2 - m.start**2) / (2 * m.accel)) for m in manoeuvres if m.code != "Constant"]
    used = sum(m.repeats * d for m, d in varying)
    squeeze = 1.0
    if used > length:
        squeeze = length / used
        note["compressed"] = {"needed": used, "length": length}
    constant = [m for m in manoeuvres if m.code == "Constant"]
    left = max(length - used * squeeze, 0.0)
    each = left / sum(m.repeats for m in constant) if constant else 0.0
    if not constant and left > 1e-9 * length:  # no constant manoeuvre: the last speed is held to the sector's end
        constant = [Manoeuvre(sector.name, "Constant", 1, manoeuvres[-1].end, manoeuvres[-1].end, 0.0)]
        each = left
    kappa = 1.0 / radius if radius > 0 else 0.0
    pieces = []
    for m, d in varying:
        dd = d * squeeze
        a = (m.end**2 - m.start**2) / (2 * dd)
        pieces += [Piece(dd, m.start, a, kappa, sector.bank, sector.grade)] * m.repeats
    for m in constant:
        if each > 0:
            pieces += [Piece(each, m.start, 0.0, kappa, sector.bank, sector.grade)] * m.repeats
    return pieces, note


def lap_pieces(data: Data, section: Section, lateral_limit: float) -> tuple[list[Piece], list]:
    """Every piece of one lap of ``section``, and the sectors changed to be drivable."""
    by_sector: dict = {}
    for m in data.manoeuvres[(section.track, section.name)]:
        by_sector.setdefault(m.sector, []).append(m)
    pieces, notes = [], []
    for sector in data.sectors[section.track]:
        if sector.name not in by_sector:
            raise DataError("maneuvers.csv", None, f"section {section.name}: no manoeuvre on sector {sector.name}")
        p, note = sector_pieces(sector, by_sector[sector.name], lateral_limit)
        pieces += p
        if note:
            notes.append({"section": section.name, "sector": sector.name, **note})
    return pieces, notes


def samples(pieces: Sequence[Piece], substeps: int) -> dict:
    """Midpoint samples of the pieces: speed, accel, curvature, bank, grade and each sample's length [m]."""
    out: dict[str, list[np.ndarray]] = {k: [] for k in ("speed", "accel", "curvature", "bank", "grade", "ds")}
    for p in pieces:
        s = (np.arange(substeps) + 0.5) / substeps * p.length
        out["speed"].append(np.sqrt(np.maximum(p.start**2 + 2 * p.accel * s, 0.0)))
        for key, value in (("accel", p.accel), ("curvature", p.curvature), ("bank", p.bank), ("grade", p.grade),
                           ("ds", p.length / substeps)):
            out[key].append(np.full(substeps, value))
    return {k: np.concatenate(v) for k, v in out.items()}


def lap_work(car: Car, pieces: Sequence[Piece], substeps: int) -> dict:
    """Per wheel (``WHEELS``): lateral and longitudinal friction work of one lap [J]; the lap's length [m]."""
    s = samples(pieces, substeps)
    f = work_function(car).map(len(s["ds"]))
    lat, lon, trac, brake = (np.array(v) for v in f(*(ca.DM(s[k]).T for k in ("speed", "accel", "curvature", "bank", "grade"))))
    return {"lateral": lat @ s["ds"], "longitudinal": lon @ s["ds"], "traction": trac @ s["ds"], "braking": brake @ s["ds"],
            "length": float(s["ds"].sum()),
            "peak_lateral_acceleration": float(np.max(s["speed"] ** 2 * s["curvature"]))}


def test_work(car: Car, data: Data, test: str, lateral_limit: float, substeps: int) -> dict:
    """A test's friction work per km of each wheel [J/km], lateral and longitudinal; what was changed."""
    lat, lon, trac, brake, dist, notes, peak = np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4), 0.0, [], 0.0
    for section in (s for s in data.sections if s.test == test):
        pieces, n = lap_pieces(data, section, lateral_limit)
        w = lap_work(car, pieces, substeps)
        lat, lon = lat + section.laps * w["lateral"], lon + section.laps * w["longitudinal"]
        trac, brake = trac + section.laps * w["traction"], brake + section.laps * w["braking"]
        dist += section.laps * w["length"]
        notes += n
        peak = max(peak, w["peak_lateral_acceleration"])
    km = dist / 1000.0
    return {"lateral": lat / km, "longitudinal": lon / km, "traction": trac / km, "braking": brake / km,
            "distance_km": km, "changed": notes,
            "peak_lateral_acceleration": peak, "wheels": list(WHEELS)}


def fit_log(measured: ArrayLike, predicted_per_coefficient: ArrayLike) -> float:
    """The coefficient k minimising sum (ln m_j - ln(k w_j))^2: ln k = mean(ln m_j - ln w_j)."""
    m, w = np.asarray(measured, float), np.asarray(predicted_per_coefficient, float)
    return float(np.exp(np.mean(np.log(m) - np.log(w))))
