"""``abrasion_validation:`` block - measured tyre abrasion against the friction-work model, one coefficient.

Per test (rural, motorway, urban) and wheel: the friction work per km of the study's two-axle vehicle
on the test's tracks and manoeuvres (``optim._proving_ground``, ``models.proving_ground``), lateral and
longitudinal. One abrasion coefficient k [mg/kJ] is fitted by least squares on the logarithms of the
per-wheel abrasion of each axle and test (six points); predicted = k x friction work. Cross-validation
fits k on each test alone and predicts the other two. The goal: each test's four-wheel abrasion and
front-to-rear ratio within ``GOAL`` (25 %) in cross-validation. The bends too sharp to drive are widened
to the block's lateral limit; the fit is repeated at each of ``sensitivity_limits``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from models.proving_ground import Car
from optim._figures import figure
from optim._plots import COLOURS, plt, to_png
from optim._proving_ground import AbrasionValidationSpec, DataError, fit_log, read, test_work
from optim.results import Section, StageResult

if TYPE_CHECKING:
    from pathlib import Path

    from optim._proving_ground import Data
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

KEY = "abrasion_validation"
BLOCK = AbrasionValidationSpec
GOAL = 0.25  # relative error the cross-validation must stay within
RIVM = {"motorway": 3.5, "rural": 5.8, "urban": 6.5}  # mg/kJ, centres of RIVM's own fit (optim._abrasion)


def applies(study: Study) -> bool:
    return study.block(KEY) is not None


def _folder(study: Study) -> Path:
    return study.folder / study.block(KEY).data


def check(study: Study) -> list:
    block = study.block(KEY)
    errors: list[tuple[tuple[str, ...], str]] = []
    if study.vehicle.n_axles != 2:
        errors.append(((KEY,), f"needs a two-axle vehicle (the study's has {study.vehicle.n_axles} axles)"))
    try:
        read(_folder(study))
    except DataError as exc:
        errors.append(((KEY, "data"), f"{block.data}/{exc}"))
    if block.slip_stiffness_per_load is None:
        errors.append(((KEY, "slip_stiffness_per_load"), "give the longitudinal slip stiffness per unit load (a tyre file's PKX1)"))
    return errors


@dataclass(frozen=True)
class TestRow(Section):
    """One test: friction work per wheel [kJ/km] (front, rear: means of the axle's two wheels), measured and
    predicted abrasion per wheel [mg/km], four wheels and the front-to-rear ratio."""

    test: str
    distance_km: float
    lateral_kJ_per_km: list[float]  # front, rear
    longitudinal_kJ_per_km: list[float]  # traction and braking together
    traction_kJ_per_km: list[float]  # driving force: acceleration, rolling resistance, drag
    braking_kJ_per_km: list[float]
    measured_mg_per_km: list[float]  # front, rear (per wheel)
    predicted_mg_per_km: list[float]
    error_percent: list[float]
    measured_total: float
    predicted_total: float
    total_error_percent: float
    measured_ratio: float
    predicted_ratio: float
    ratio_error_percent: float
    peak_lateral_acceleration: float


# the per-test maps below (test name -> number) stay maps: their keys are the block's tests, which the
# study chooses (``tests:``), so they are data, not fields
@dataclass(frozen=True)
class CrossRow(Section):
    """The coefficient fitted on one test alone, and each test's errors predicted with it."""

    fitted_on: str
    coefficient_mg_per_kJ: float
    total_error_percent: dict[str, float]  # predicted test -> error of its four-wheel abrasion
    ratio_error_percent: dict[str, float]


@dataclass(frozen=True)
class LimitRow(Section):
    """The fit with the bends widened to another lateral limit [m/s^2]."""

    lateral_limit: float
    coefficient_mg_per_kJ: float
    total_error_percent: dict[str, float]  # test -> error
    ratio_error_percent: dict[str, float]
    distance_km: dict[str, float]  # test -> its distance at this limit


@dataclass(frozen=True)
class Widened(Section):
    """A bend too sharp for the lateral limit at its highest speed, widened to it."""

    radius: float  # [m]
    length: float  # [m]
    asked: float  # the lateral acceleration the tabulated bend asks [m/s^2]


@dataclass(frozen=True)
class Compressed(Section):
    """A sector whose speed changes need more than its length, compressed to it."""

    needed: float  # [m]
    length: float  # [m]


@dataclass(frozen=True)
class ChangedSector(Section):
    """A tabulated sector made drivable (``optim._proving_ground.sector_pieces``)."""

    test: str
    section: str
    sector: str
    widened: Widened | None = None
    compressed: Compressed | None = None
    OPTIONAL = ("widened", "compressed")


@dataclass(frozen=True)
class CarBasis(Section):
    """The two-axle vehicle the friction work is computed for (``models.proving_ground.Car``), SI."""

    vehicle: str  # the study's preset
    mass: float
    wheelbase: float
    front_share: float  # of the weight on the front axle
    cg_height: float
    track: float
    tyre: str | None  # the front axle's tyre file
    slip_stiffness_per_load: float
    drag_area: float
    rolling_resistance: float
    rotating_fraction: float
    brake_front: float


@dataclass(frozen=True)
class ValidationSection(Section):
    coefficient_mg_per_kJ: float
    lateral_limit: float
    tests: list[TestRow]
    cross_validation: list[CrossRow]
    sensitivity: list[LimitRow]
    goal_met: bool
    misses: list[str]  # sentences
    changed_sectors: list[ChangedSector]  # how the tabulated sectors were made drivable
    car: CarBasis


SECTION = ValidationSection


def car_of(study: Study, data: Data) -> Car:
    """The study's two-axle vehicle as ``models.proving_ground.Car`` (tyres: each axle's file where it has one)."""
    block = study.block(KEY)
    front, rear = study.vehicle.axles
    tyre = [getattr(a.tyre, "saturating", None) or a.tyre for a in (front, rear)]
    return Car(mass=study.vehicle.mass, wheelbase=front.x - rear.x, front_share=front.load / (front.load + rear.load),
               cg_height=study.vehicle.cg_height, track=front.track_width or 1.5, tyre_front=tyre[0], tyre_rear=tyre[1],
               slip_stiffness_per_load=block.slip_stiffness_per_load, drag_area=data.drag_area,
               rolling_resistance=block.rolling_resistance, rotating_fraction=block.rotating_fraction,
               brake_front=block.brake_front)


def _pct(p: float, m: float) -> float:
    return 100.0 * (p / m - 1.0)


def evaluate(car: Car, data: Data, tests: list[str], limit: float, substeps: int) -> dict:
    """Per test: per-wheel friction work [kJ/km] (front, rear means), distance and changes; at one lateral limit."""
    out = {}
    for t in tests:
        w = test_work(car, data, t, limit, substeps)
        lat, lon = w["lateral"] / 1000.0, w["longitudinal"] / 1000.0
        tr, br = w["traction"] / 1000.0, w["braking"] / 1000.0
        out[t] = {"lateral": [lat[:2].mean(), lat[2:].mean()], "longitudinal": [lon[:2].mean(), lon[2:].mean()],
                  "traction": [tr[:2].mean(), tr[2:].mean()], "braking": [br[:2].mean(), br[2:].mean()],
                  "distance_km": w["distance_km"], "changed": w["changed"], "peak": w["peak_lateral_acceleration"]}
        out[t]["work"] = [a + b for a, b in zip(out[t]["lateral"], out[t]["longitudinal"])]
    return out


def fit(data: Data, works: dict, tests: list[str]) -> float:
    measured = [data.measured[t][a] for t in tests for a in ("front", "rear")]
    return fit_log(measured, [works[t]["work"][i] for t in tests for i in (0, 1)])


def _errors(data: Data, works: dict, k: float, tests: list[str]) -> tuple[dict, dict]:
    total = {t: _pct(2 * k * sum(works[t]["work"]), data.measured[t]["total"]) for t in tests}
    ratio = {t: _pct(works[t]["work"][0] / works[t]["work"][1], data.measured[t]["front"] / data.measured[t]["rear"])
             for t in tests}
    return total, ratio


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    block = study.block(KEY)
    data = read(_folder(study))
    car = car_of(study, data)
    tests = list(block.tests)
    works = evaluate(car, data, tests, block.lateral_limit, block.substeps)
    k = fit(data, works, tests)
    rows = []
    for t in tests:
        w, m = works[t], data.measured[t]
        pred = [k * x for x in w["work"]]
        meas = [m["front"], m["rear"]]
        rows.append(TestRow(t, w["distance_km"], w["lateral"], w["longitudinal"], w["traction"], w["braking"], meas, pred,
                            [_pct(p, q) for p, q in zip(pred, meas)], m["total"], 2 * sum(pred), _pct(2 * sum(pred), m["total"]),
                            m["front"] / m["rear"], pred[0] / pred[1], _pct(pred[0] / pred[1], m["front"] / m["rear"]), w["peak"]))
    cross = []
    for t in tests:
        kt = fit(data, works, [t])
        others = [o for o in tests if o != t]
        total, ratio = _errors(data, works, kt, others)
        cross.append(CrossRow(t, kt, total, ratio))
    sens = []
    for limit in sorted(set(block.sensitivity_limits) | {block.lateral_limit}):
        wl = works if limit == block.lateral_limit else evaluate(car, data, tests, limit, block.substeps)
        kl = fit(data, wl, tests)
        total, ratio = _errors(data, wl, kl, tests)
        sens.append(LimitRow(limit, kl, total, ratio, {t: wl[t]["distance_km"] for t in tests}))
    misses = _misses(rows, cross)
    changed = _changed(works)
    section = ValidationSection(k, block.lateral_limit, rows, cross, sens, not misses, misses, changed, _car_basis(car, study))
    text = _markdown(section, study, block)
    return StageResult(KEY, data=section, lead=text, figures={"abrasion_validation.png": _figure(section, study.name)})


def _misses(rows: list[TestRow], cross: list[CrossRow]) -> list:
    out = []
    for c in cross:
        for t, e in c.total_error_percent.items():
            if abs(e) > 100 * GOAL:
                out.append(f"fitted on {c.fitted_on} ({c.coefficient_mg_per_kJ:.3g} mg/kJ), the {t} test's four-wheel "
                           f"abrasion is {e:+.0f} %")
    for r in rows:
        if abs(r.ratio_error_percent) > 100 * GOAL:
            out.append(f"the {r.test} test's front-to-rear ratio is {r.predicted_ratio:.2f} against {r.measured_ratio:.2f} "
                       f"measured ({r.ratio_error_percent:+.0f} %; the ratio does not depend on the coefficient)")
    return out


def _changed(works: dict) -> list[ChangedSector]:
    seen, out = set(), []
    for t, w in works.items():
        for n in w["changed"]:
            key = (t, n["sector"], tuple(sorted(k for k in n if k in ("widened", "compressed"))))
            if key in seen:
                continue
            seen.add(key)
            out.append(ChangedSector.from_dict({"test": t, **n}))
    return out


def _car_basis(car: Car, study: Study) -> CarBasis:
    return CarBasis(vehicle=study.vehicle.name, mass=car.mass, wheelbase=car.wheelbase, front_share=car.front_share,
                    cg_height=car.cg_height, track=car.track, tyre=getattr(car.tyre_front, "file", None),
                    slip_stiffness_per_load=car.slip_stiffness_per_load, drag_area=car.drag_area,
                    rolling_resistance=car.rolling_resistance, rotating_fraction=car.rotating_fraction,
                    brake_front=car.brake_front)


def _f(v: float, d: int = 3) -> str:
    return f"{v:.{d}g}"


def _markdown(s: ValidationSection, study: Study, block: AbrasionValidationSpec) -> str:
    c = s.car
    parts = ["## Validation against measured abrasion (LEON-T tests at IDIADA)"]
    verdict = ("**The goal is met**: one coefficient predicts each test's four-wheel abrasion and front-to-rear ratio "
               f"within {100 * GOAL:.0f} % in cross-validation." if s.goal_met else
               f"**The goal is not met** (each test's four-wheel abrasion and front-to-rear ratio within {100 * GOAL:.0f} % "
               "in cross-validation): " + "; ".join(s.misses) + ".")
    parts.append(f"One abrasion coefficient fitted to all tests (least squares on the logarithms of each axle's "
                 f"per-wheel abrasion): **k = {s.coefficient_mg_per_kJ:.3g} mg/kJ** of this model's friction work. {verdict} "
                 f"RIVM's own friction-work model needs about {RIVM['motorway']} (motorway), {RIVM['rural']} (rural) and "
                 f"{RIVM['urban']} (urban) mg/kJ for the same tests; a coefficient fitted here holds only for this model's "
                 "friction work (its slip stiffnesses), not as a property of the rubber.")
    rows = ["| test | distance [km] | axle | lateral [kJ/km] | traction [kJ/km] | braking [kJ/km] | measured [mg/km] "
            "| predicted [mg/km] | error |", "|---|---|---|---|---|---|---|---|---|"]
    for r in s.tests:
        for i, axle in enumerate(("front", "rear")):
            rows.append(f"| {r.test} | {r.distance_km:.1f} | {axle} | {_f(r.lateral_kJ_per_km[i])} | {_f(r.traction_kJ_per_km[i])} "
                        f"| {_f(r.braking_kJ_per_km[i])} "
                        f"| {r.measured_mg_per_km[i]:.0f} | {r.predicted_mg_per_km[i]:.0f} | {r.error_percent[i]:+.0f} % |")
    parts.append("Per wheel (the mean of the axle's two wheels; measured: the mean over five tyre brands and five "
                 "test repetitions), friction work per km and abrasion. Traction is the slip work of the driving force "
                 "(acceleration, rolling resistance and drag; front-wheel drive), braking that of the brakes:\n\n"
                 + "\n".join(rows))
    rows = ["| test | four wheels measured [mg/km] | predicted | error | front/rear measured | predicted | error | peak a_y [m/s^2] |",
            "|---|---|---|---|---|---|---|---|"]
    for r in s.tests:
        rows.append(f"| {r.test} | {r.measured_total:.0f} | {r.predicted_total:.0f} | {r.total_error_percent:+.0f} % | "
                    f"{r.measured_ratio:.2f} | {r.predicted_ratio:.2f} | {r.ratio_error_percent:+.0f} % | {r.peak_lateral_acceleration:.2f} |")
    parts.append("\n".join(rows))
    tests = [r.test for r in s.tests]
    rows = ["| fitted on | k [mg/kJ] | " + " | ".join(f"{t}: four wheels" for t in tests) + " | "
            + " | ".join(f"{t}: front/rear" for t in tests) + " |", "|---|---|" + "---|" * (2 * len(tests))]
    for cr in s.cross_validation:
        rows.append(f"| {cr.fitted_on} | {cr.coefficient_mg_per_kJ:.3g} | "
                    + " | ".join(f"{cr.total_error_percent[t]:+.0f} %" if t in cr.total_error_percent else "(fit)" for t in tests) + " | "
                    + " | ".join(f"{cr.ratio_error_percent[t]:+.0f} %" if t in cr.ratio_error_percent else "-" for t in tests) + " |")
    parts.append("**Cross-validation**: the coefficient fitted on one test's two axles alone, the other tests predicted "
                 "(errors of the prediction against the measurement):\n\n" + "\n".join(rows))
    rows = ["| lateral limit [m/s^2] | k [mg/kJ] | " + " | ".join(f"{t}: four wheels" for t in tests) + " | "
            + " | ".join(f"{t}: km driven" for t in tests) + " |", "|---|---|" + "---|" * (2 * len(tests))]
    for lr in s.sensitivity:
        mark = " (used)" if lr.lateral_limit == s.lateral_limit else ""
        rows.append(f"| {lr.lateral_limit:g}{mark} | {lr.coefficient_mg_per_kJ:.3g} | "
                    + " | ".join(f"{lr.total_error_percent[t]:+.0f} %" for t in tests) + " | "
                    + " | ".join(f"{lr.distance_km[t]:.1f}" for t in tests) + " |")
    ks = [lr.coefficient_mg_per_kJ for lr in s.sensitivity]
    parts.append("**Drivable paths.** The tabulated track is a schematic: its 3.6 m turnover sectors (35 deg on a 5.85 m "
                 "radius) would ask 5.3-21 m/s^2. Every bend that asks more than the lateral limit at its highest speed is "
                 "widened to that limit, keeping its heading change (radius v^2/limit, length radius x angle); where a "
                 "sector's accelerations and decelerations do not fit in its length they are compressed to it. "
                 f"The fitted coefficient over the limits below ranges {min(ks):.3g}-{max(ks):.3g} mg/kJ "
                 f"({100 * (max(ks) / min(ks) - 1):.0f} %):\n\n" + "\n".join(rows))
    changed = []
    for n in s.changed_sectors:
        if n.widened is not None:
            w = n.widened
            changed.append(f"{n.section} {n.sector}: {w.asked:.1f} m/s^2 asked, radius {w.radius:.1f} m, {w.length:.1f} m")
        if n.compressed is not None:
            q = n.compressed
            changed.append(f"{n.section} {n.sector}: manoeuvres need {q.needed:.1f} m of {q.length:.1f} m, compressed")
    if changed:
        parts.append(f"Sectors changed at {s.lateral_limit:g} m/s^2: " + "; ".join(changed) + ".")
    parts.append(
        "**What the model leaves out.** Low-speed scrub of the steered wheels (turn slip and the toe-out of the "
        "steering geometry at large steering angles: the urban loop's turnovers and the parking manoeuvre), which "
        "falls on the front wheels and grows in urban driving; the tyre's non-linear slip beyond small friction use; "
        "camber and toe on straights; the road's texture and temperature; and the wheels' dynamic loads. The "
        "front-to-rear ratio does not depend on the coefficient, so a ratio that misses says where the friction work "
        "itself is wrong.")
    parts.append(
        f"**Basis.** Vehicle `{c.vehicle}`: {c.mass:g} kg, wheelbase {c.wheelbase:.3g} m, {100 * c.front_share:.0f} % "
        f"of the weight on the front axle, CG height {c.cg_height:g} m, track {c.track:g} m, front-wheel drive; tyre "
        f"file `{c.tyre}` (cornering stiffness at each wheel's load, linear in slip); longitudinal slip stiffness "
        f"{c.slip_stiffness_per_load:g} x wheel load; drag area c_d A = {c.drag_area:.3g} m^2 (the data's vehicle); "
        f"rolling resistance {c.rolling_resistance:g}; rotating mass {100 * c.rotating_fraction:.0f} %; braking "
        f"{100 * c.brake_front:.0f} % front. Data: RIVM, rivm-syso/tyre-friction-abrasion-emission (Meesters and Quik; "
        f"EUPL-1.2), the LEON-T abrasion tests, copied in `{block.data}/` with its README. See docs/validation.md.")
    parts.append("![measured against predicted abrasion per wheel](abrasion_validation.png)")
    return "\n\n".join(parts)


@figure
def _figure(s: ValidationSection, name: str) -> bytes:
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.8))
    lo = min(min(r.measured_mg_per_km + r.predicted_mg_per_km) for r in s.tests) * 0.6
    hi = max(max(r.measured_mg_per_km + r.predicted_mg_per_km) for r in s.tests) * 1.6
    x = np.array([lo, hi])
    ax[0].plot(x, x, "k-", lw=0.8, label="measured = predicted")
    ax[0].fill_between(x, x * (1 - GOAL), x * (1 + GOAL), color="0.85", label=f"+-{100 * GOAL:.0f} %")
    for k, r in enumerate(s.tests):
        for i, (axle, marker) in enumerate((("front", "o"), ("rear", "s"))):
            ax[0].plot(r.measured_mg_per_km[i], r.predicted_mg_per_km[i], marker, color=COLOURS[k % len(COLOURS)],
                       label=f"{r.test}, {axle}")
    ax[0].set_xscale("log")
    ax[0].set_yscale("log")
    ax[0].set_xlabel("measured abrasion per wheel [mg/km]")
    ax[0].set_ylabel(f"predicted, k = {s.coefficient_mg_per_kJ:.3g} mg/kJ [mg/km]")
    ax[0].legend(fontsize=7)
    tests = [r.test for r in s.tests]
    width = 0.38
    pos = np.arange(len(tests))
    ax[1].bar(pos - width / 2, [r.measured_ratio for r in s.tests], width, color="0.5", label="measured")
    ax[1].bar(pos + width / 2, [r.predicted_ratio for r in s.tests], width, color=COLOURS[0], label="model")
    ax[1].set_xticks(pos, tests)
    ax[1].set_ylabel("front-to-rear abrasion ratio [-]")
    ax[1].legend(fontsize=8)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(f"{name}: measured against predicted abrasion", fontsize=10)
    fig.tight_layout()
    return to_png(fig, layout=False)
