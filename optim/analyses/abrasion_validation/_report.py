"""The report text of the validation against measured abrasion, from its typed section."""
from __future__ import annotations

from typing import TYPE_CHECKING

from optim.analyses.abrasion_validation._engine import GOAL

if TYPE_CHECKING:
    from optim.analyses.abrasion_validation._sections import CrossRow, TestRow, ValidationSection
    from optim.analyses.abrasion_validation._spec import AbrasionValidationSpec

RIVM = {"motorway": 3.5, "rural": 5.8, "urban": 6.5}  # mg/kJ, centres of RIVM's own fit (optim.core._abrasion)


def misses(rows: list[TestRow], cross: list[CrossRow]) -> list:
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


def _f(v: float, d: int = 3) -> str:
    return f"{v:.{d}g}"


def markdown(s: ValidationSection, block: AbrasionValidationSpec) -> str:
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
