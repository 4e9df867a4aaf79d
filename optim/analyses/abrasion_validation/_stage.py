"""``abrasion_validation:`` block - measured tyre abrasion against the friction-work model, one coefficient.

Per test (rural, motorway, urban) and wheel: the friction work per km of the study's two-axle vehicle
on the test's tracks and manoeuvres (``_proving_ground``, ``models.proving_ground``), lateral and
longitudinal. One abrasion coefficient k [mg/kJ] is fitted by least squares on the logarithms of the
per-wheel abrasion of each axle and test (six points); predicted = k x friction work (``_engine``).
Cross-validation fits k on each test alone and predicts the other two. The goal: each test's four-wheel
abrasion and front-to-rear ratio within ``GOAL`` (25 %) in cross-validation. The bends too sharp to drive
are widened to the block's lateral limit; the fit is repeated at each of ``sensitivity_limits``.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from optim.analyses.abrasion_validation import _report as report
from optim.analyses.abrasion_validation._engine import KEY, car_of, errors, evaluate, fit, pct
from optim.analyses.abrasion_validation._plots import measured_against_predicted
from optim.analyses.abrasion_validation._proving_ground import DataError, read
from optim.analyses.abrasion_validation._sections import (
    CarBasis,
    ChangedSector,
    CrossRow,
    LimitRow,
    TestRow,
    ValidationSection,
)
from optim.analyses.abrasion_validation._spec import AbrasionValidationSpec
from optim.results import StageResult

if TYPE_CHECKING:
    from pathlib import Path

    from models.proving_ground import Car
    from optim.analyses.abrasion_validation._engine import TestWork
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

BLOCK = AbrasionValidationSpec
SECTION = ValidationSection


def applies(study: Study) -> bool:
    return study.block(KEY) is not None


def _folder(study: Study) -> Path:
    return study.folder / study.block(KEY).data


def check(study: Study) -> list:
    block = study.block(KEY)
    problems: list[tuple[tuple[str, ...], str]] = []
    if study.vehicle.n_axles != 2:
        problems.append(((KEY,), f"needs a two-axle vehicle (the study's has {study.vehicle.n_axles} axles)"))
    try:
        read(_folder(study))
    except DataError as exc:
        problems.append(((KEY, "data"), f"{block.data}/{exc}"))
    if block.slip_stiffness_per_load is None:
        problems.append(((KEY, "slip_stiffness_per_load"), "give the longitudinal slip stiffness per unit load (a tyre file's PKX1)"))
    return problems


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    block: AbrasionValidationSpec = study.block(KEY)
    data = read(_folder(study))
    car = car_of(study, data)
    tests: list[str] = list(block.tests)
    works = evaluate(car, data, tests, block.lateral_limit, block.substeps)
    k = fit(data, works, tests)
    rows = []
    for t in tests:
        w, m = works[t], data.measured[t]
        pred = [k * x for x in w.work]
        meas = [m["front"], m["rear"]]
        rows.append(TestRow(t, w.distance_km, w.lateral, w.longitudinal, w.traction, w.braking, meas, pred,
                            [pct(p, q) for p, q in zip(pred, meas)], m["total"], 2 * sum(pred), pct(2 * sum(pred), m["total"]),
                            m["front"] / m["rear"], pred[0] / pred[1], pct(pred[0] / pred[1], m["front"] / m["rear"]), w.peak))
    cross = []
    for t in tests:
        kt = fit(data, works, [t])
        others = [o for o in tests if o != t]
        total, ratio = errors(data, works, kt, others)
        cross.append(CrossRow(t, kt, total, ratio))
    sens = []
    for limit in sorted(set(block.sensitivity_limits) | {block.lateral_limit}):
        wl = works if limit == block.lateral_limit else evaluate(car, data, tests, limit, block.substeps)
        kl = fit(data, wl, tests)
        total, ratio = errors(data, wl, kl, tests)
        sens.append(LimitRow(limit, kl, total, ratio, {t: wl[t].distance_km for t in tests}))
    misses = report.misses(rows, cross)
    changed = _changed(works)
    section = ValidationSection(k, block.lateral_limit, rows, cross, sens, not misses, misses, changed, _car_basis(car, study))
    return StageResult(KEY, data=section, lead=report.markdown(section, block),
                       figures={"abrasion_validation.png": measured_against_predicted(section, study.name)})


def _changed(works: dict[str, TestWork]) -> list[ChangedSector]:
    seen, out = set(), []
    for t, w in works.items():
        for n in w.changed:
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
