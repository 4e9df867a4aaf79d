"""Tyres: the linear model against the saturating tyre of the same file, side by side.

Runs for every study whose axles name a tyre file (every preset does). For the
baseline, and the optimum when the study optimises, it gives per speed the
lateral acceleration, the friction limit on the same circle, the friction
utilisation and the total wear under both tyre models (``tyre_model`` linear:
each file linearised at its static load; magic_formula: the file's PAC2002
formula with load transfer); the difference flags points where the linear
model is off by more than 5 %. With a design block it also re-optimises under
the other tyre model, so the design verdict is shown under both; with a
``transient`` block whose claim names the worst axle it checks that claim on
the settled (steady-state) wear under both tyre models. With a ``bound`` block
on a fixed path it says what the convex bound is a bound of: the linear
model's (``optim.analyses.bound._engine``), and, for the saturating tyres, the relaxation bound
of ``optim.analyses.bound._saturating``, each against its own model's wear. The figure
draws each axle's force-slip curve (per tyre, at its static load and at the
outer/inner loads of the fastest point) with the operating points marked.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models.axles import on_tyre_model, tyre_of
from models.maneuvers import KINDS
from models.nonlinear import friction_limit
from models.steady_state import vehicle_outputs
from models.tyres import Linear, MagicFormula
from optim._design import vehicle_at
from optim._figures import figure
from optim._optimize import design_dict, solve_local
from optim._plots import COLOURS, plt, to_png
from optim.analyses.bound import _saturating as bound_saturating
from optim.analyses.bound._engine import solve_bound, steerable_axles
from optim.objectives import axle_values, reduce
from optim.problem import build_problem
from optim.results import Section, StageResult
from optim.stages._variants import on_model
from optim.study import steady_state_problem

if TYPE_CHECKING:
    from models.vehicle import Axle, Vehicle
    from optim._caches import Caches
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Maneuver, Study

KEY = "tyres"
BLOCK = None  # no block: it runs for every vehicle whose tyres saturate
FLAG = 0.05


@dataclass(frozen=True)
class TyresSection(Section):
    """results.json ``tyres``: the linear model against the saturating tyre of the same files (SI)."""

    speeds: list  # m/s
    flag_threshold: float  # the linear model's wear error flagged above this (relative)
    baseline: dict  # per model per speed: a_y, friction limit and use, wear, slips, forces, tyre loads; the difference
    axles: list  # name, tyres, tyre (its describe())
    settled_claim: dict | None = None  # a step response's worst-axle claim on the settled wear, per model
    transient_speeds: list | None = None  # m/s
    optimum: dict | None = None  # as baseline, at the optimum's design
    optimum_by_model: dict | None = None  # the design re-optimised under each model
    bounds: dict | None = None  # the convex bound of each model against that model's wear
    OPTIONAL = ("settled_claim", "transient_speeds", "optimum", "optimum_by_model", "bounds")


SECTION = TyresSection


def applies(study: Study) -> bool:

    if KINDS[study.maneuver.kind].STATIONS:  # a route's equivalent stations are exact for linear tyres only
        return False
    return all(isinstance(a.tyre, MagicFormula) or (isinstance(a.tyre, Linear) and a.tyre.saturating is not None)
               for a in study.vehicle.axles)


def check(study: Study) -> list:
    return []


def _linear_with_friction(vehicle: Vehicle) -> Vehicle:
    """Every axle linearised, with mu = the file's PDY1 for the friction check."""
    lin = on_tyre_model(vehicle, "linear")
    return replace(lin, axles=tuple(replace(a, mu=_tyre_file(a).friction_coefficient()) for a in lin.axles))


def _linear_tyre(axle: Axle) -> Linear:
    """The tyre of an axle on the linear model (``on_tyre_model(..., "linear")``)."""
    assert isinstance(axle.tyre, Linear), f"axle '{axle.name}' is not on the linear model"
    return axle.tyre


def _tyre_file(axle: Axle) -> MagicFormula:
    """The file a linearised axle's tyre rests on: every axle has one where the stage applies (``applies``)."""
    file = _linear_tyre(axle).saturating
    assert file is not None, f"axle '{axle.name}' has no tyre file"
    return file


def _point_table(vehicle: Vehicle, m: Maneuver) -> dict:
    lin, sat = _linear_with_friction(vehicle), on_tyre_model(vehicle, "magic_formula")
    tables: dict[str, dict] = {}
    for label, veh in (("linear", lin), ("magic_formula", sat)):
        o = vehicle_outputs(veh, m.kind, m.value, m.speeds, m.abrasion, m.distance)
        ok = [steady_state_problem(o, j) is None for j in range(len(m.speeds))]
        radius = m.radius  # given for every fixed_path maneuver (the study schema)
        radii = [radius if m.kind == "fixed_path" and radius is not None else abs(V / o["yaw_rate"][0, j])
                 for j, V in enumerate(m.speeds)]
        lims = {}
        for R in sorted(set(round(r, 9) for r in radii)):
            lims[R] = friction_limit(veh, R)["lateral_acceleration"]
        tables[label] = {
            "steady_state": ok,
            "lateral_acceleration": o["lateral_acceleration"].ravel().tolist(),
            "friction_limit_lateral_acceleration": [lims[round(r, 9)] if np.isfinite(lims[round(r, 9)]) else None for r in radii],
            "friction_utilisation": o["friction_utilisation"].ravel().tolist(),
            "total_wear": o["wear"].sum(axis=0).tolist(),
            "wear": o["wear"].T.tolist(),
            "slip_angles": o["slip_angles"].T.tolist(),
            "lateral_forces": o["lateral_forces"].T.tolist(),
            "tyre_loads_outer": o["tyre_loads_outer"].T.tolist(),
            "tyre_loads_inner": o["tyre_loads_inner"].T.tolist(),
        }
    lw, sw = np.array(tables["linear"]["total_wear"]), np.array(tables["magic_formula"]["total_wear"])
    diff = np.where(tables["magic_formula"]["steady_state"], lw / sw - 1, np.nan)
    return {**tables, "linear_model_wear_difference": [None if not np.isfinite(x) else float(x) for x in diff],
            "flagged": [bool(not np.isfinite(x) or abs(x) > FLAG) for x in diff]}


def _reoptimise(study: Study, model: str, caches: Caches | None = None) -> dict:

    try:
        st = replace(study, vehicle=on_tyre_model(study.vehicle, model))
        problem = build_problem(st, caches=caches)
        result = solve_local(problem)
        f, f0 = problem.objective_at(result.x), problem.objective_at(problem.baseline)
        return {"status": result.status, "success": bool(result.success), "design": design_dict(problem, result.x),
                "objective": f, "objective_baseline": f0, "objective_change_percent": 100.0 * (f / f0 - 1)}
    except Exception as exc:  # a model that cannot be optimised is reported, never a crash of the run
        return {"status": f"failed: {exc.__class__.__name__}: {str(exc).splitlines()[0][:200]}", "success": False}


def settled_claim(study: Study) -> dict | None:
    """The step response's claim (``transient.expect.worst_axle``) on the settled wear under each tyre model."""
    block = study.block("transient")
    if block is None or block.expect is None or not block.expect.worst_axle:
        return None

    want, names, speeds = block.expect.worst_axle, study.vehicle.axle_names, [v / 3.6 for v in block.speeds_kmh]
    out = {}
    for model in ("linear", "magic_formula"):
        o = vehicle_outputs(on_model(study.vehicle, model), "step_steer", study.maneuver.steer, speeds,
                            study.maneuver.abrasion, study.maneuver.distance)
        reasons = [steady_state_problem(o, j) for j in range(len(speeds))]
        worst = [names[int(np.argmax(o["wear"][:, j]))] for j in range(len(speeds))]
        bad = [f"{v * 3.6:g} km/h: " + (f"no steady state ({why})" if why else w)
               for v, w, why in zip(speeds, worst, reasons) if why or w != want]
        out[model] = {"check": f"{want} has the largest settled wear rate at every speed", "holds": not bad,
                      "value": "yes" if not bad else "no (" + ", ".join(bad) + ")", "worst_axle": worst,
                      "lateral_acceleration": o["lateral_acceleration"].ravel().tolist(),
                      "wear": o["wear"].T.tolist(), "steady_state_reason": reasons}
    return out


def _measure(vehicle: Vehicle, study: Study, measure: str) -> float:
    """The objective's measure of ``vehicle`` on its own tyres (speed-weighted axle sums, chosen axles)."""
    m, obj = study.maneuver, study.objective
    o = vehicle_outputs(vehicle, m.kind, m.value, m.speeds, m.abrasion, m.distance)
    work = -o["lateral_forces"] * o["slip_angles"]  # J/m per axle
    return reduce(measure, np.array(axle_values(measure, ca.DM(o["wear"]), ca.DM(work), obj)).ravel())


def bounds(study: Study, optimum_vehicle: Vehicle | None, caches: Caches | None = None) -> dict | None:
    """The convex bound of each tyre model for the optimum's (or the baseline's) vehicle, against that model's wear."""
    block = study.block("bound")
    if block is None or study.maneuver.kind != "fixed_path":
        return None

    measure = study.objective.measure
    which = "optimum" if optimum_vehicle is not None else "baseline"
    designs = {"baseline": study.vehicle, **({"optimum": optimum_vehicle} if optimum_vehicle is not None else {})}
    lin = {k: on_tyre_model(v, "linear") for k, v in designs.items()}
    sat = {k: on_tyre_model(v, "magic_formula") for k, v in designs.items()}
    steerable = steerable_axles(lin[which], study.variables, block.steerable)
    linear: dict[str, object] = {"objective": {k: _measure(v, study, measure) for k, v in lin.items()},
              "steerable": [lin[which].axle_names[i] for i in steerable]}
    if study.vehicle.tyre_setup().all_linear:  # the bound stage has it: not computed twice
        linear.update(bound=None, in_section="bound")
    else:
        sol = solve_bound(lin[which], study.maneuver, study.objective, measure=measure, steerable=steerable, caches=caches)
        linear.update(bound=sol.fun, status=sol.status)
    saturating = bound_saturating.solve(sat[which], study.maneuver, study.objective, measure)
    out = {"measure": measure, "vehicle": which, "linear": linear,
           "magic_formula": {**saturating.to_dict(), "bound": saturating.fun,
                             "objective": {k: _measure(v, study, measure) for k, v in sat.items()}}}
    if study.vehicle.tyre_setup().exact:  # both bounds are the small-angle model's; the objectives are not
        out["basis"] = {"kinematics": "small_angle", "study_kinematics": "exact", "applies": False}
    return out


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    m = study.maneuver
    baseline = _point_table(study.vehicle, m)
    claim = settled_claim(study)
    transient = study.block("transient")  # settled_claim has a claim only from the transient block
    optimum_vehicle, optimum, optimum_by_model = None, None, None
    if study.variables and core.optimum is not None:
        values = [core.optimum.design[v.label] for v in study.variables]
        optimum_vehicle = vehicle_at(study.vehicle, study.variables, values)
        optimum = _point_table(optimum_vehicle, m)
        optimum_by_model = {model: _reoptimise(study, model, ctx.caches) for model in ("linear", "magic_formula")}
    section = TyresSection(
        speeds=list(m.speeds), flag_threshold=FLAG, baseline=baseline,
        axles=[{"name": a.name, "tyres": a.tyres, "tyre": tyre_of(a).describe()} for a in study.vehicle.axles],
        settled_claim=claim,
        transient_speeds=[v / 3.6 for v in transient.speeds_kmh] if claim is not None and transient is not None else None,
        optimum=optimum, optimum_by_model=optimum_by_model, bounds=bounds(study, optimum_vehicle, ctx.caches))
    return StageResult(KEY, data=section, markdown=markdown(section, m),
                       figures={"tyres.png": force_slip_figure(_curves(study.vehicle, section), study.name)})


def _curves(vehicle: Vehicle, section: TyresSection) -> dict:
    """Per axle: per-tyre force-slip curves (static, outer, inner load at the fastest point) and operating points."""
    sat = on_tyre_model(vehicle, "magic_formula")
    lin = on_tyre_model(vehicle, "linear")
    base = section.baseline
    speeds = section.speeds
    j = len(speeds) - 1
    ok = [k for k, s in enumerate(base["magic_formula"]["steady_state"]) if s]
    j = ok[-1] if ok else j
    axles = []
    for i, (a_sat, a_lin) in enumerate(zip(sat.axles, lin.axles)):
        half = a_sat.tyres / 2
        amax = max(0.14, 1.5 * max(abs(base["magic_formula"]["slip_angles"][k][i]) for k in range(len(speeds))))
        alpha = np.linspace(-amax, amax, 401)
        loads = {"static": a_sat.load / a_sat.tyres, "outer": base["magic_formula"]["tyre_loads_outer"][j][i],
                 "inner": base["magic_formula"]["tyre_loads_inner"][j][i]}
        curves = {k: [float(tyre_of(a_sat).lateral_force(x, fz)) for x in alpha] for k, fz in loads.items()}
        axles.append({
            "name": a_sat.name, "alpha": alpha.tolist(), "curves": curves, "loads": loads, "speed_index": j,
            "linear": (-_linear_tyre(a_lin).stiffness * alpha).tolist(),
            "points_linear": [(base["linear"]["slip_angles"][k][i], base["linear"]["lateral_forces"][k][i] / (2 * half))
                              for k in range(len(speeds))],
            "points_magic_formula": [(base["magic_formula"]["slip_angles"][k][i], base["magic_formula"]["lateral_forces"][k][i] / (2 * half))
                                     for k in range(len(speeds)) if base["magic_formula"]["steady_state"][k]],
        })
    return {"axles": axles, "speeds_kmh": [v * 3.6 for v in speeds]}


@figure
def force_slip_figure(curves: dict, title: str) -> bytes:
    axles = curves["axles"]
    n = len(axles)
    fig, axs = plt.subplots(1, n, figsize=(3.6 * n, 3.8), squeeze=False)
    for i, (ax, a) in enumerate(zip(axs[0], axles)):
        deg = np.degrees(a["alpha"])
        ax.plot(deg, np.array(a["linear"]) / 1e3, ":", color="0.4", label="linear")
        loads = []
        for k, style in (("static", "-"), ("outer", "--"), ("inner", "-.")):
            loads += ax.plot(deg, np.array(a["curves"][k]) / 1e3, style, color=COLOURS[0],
                             label=f"Magic Formula, {k} {a['loads'][k] / 1e3:.1f} kN")
        for key, marker, colour in (("points_linear", "s", COLOURS[1]), ("points_magic_formula", "o", COLOURS[2])):
            if a[key]:
                pa, pf = np.array(a[key]).T
                ax.plot(np.degrees(pa), pf / 1e3, marker, color=colour, ms=4, ls="none",
                        label="operating points, " + ("linear" if key == "points_linear" else "saturating") + " (mean per tyre)")
        ax.set_xlabel("slip angle alpha [deg]")
        ax.set_ylabel("lateral force per tyre Fy [kN]")
        ax.set_title(a["name"])
        ax.grid(True, alpha=0.3)
        # every axle carries its own loads; the first panel also explains the other lines
        ax.legend(handles=None if i == 0 else loads, fontsize=6)
    fig.suptitle(f"{title}: force-slip curves per tyre (outer/inner at the fastest steady point)", fontsize=9)
    return to_png(fig)


def _fmt(x: float | None, spec: str = ".3g") -> str:
    return "-" if x is None else format(x, spec)


def markdown(section: TyresSection, m: Maneuver) -> str:
    data = section.to_dict()  # as results.json holds it
    lines = ["## Tyres: linear against saturating (Magic Formula)", "",
             "Each axle's tyre file, linearised at its static load (the paper's linear model) and on its PAC2002 formula "
             "with lateral load transfer. Wear is the friction work W = Ab S (-F alpha) F_N/F_N0 under both; "
             f"points where the linear model's total wear differs by more than {100 * data['flag_threshold']:.0f} % are flagged. "
             "The friction limit is the largest a_y with a steady state on the same circle.", ""]
    for case in ("baseline", "optimum"):
        if case not in data:
            continue
        t = data[case]
        lines += [f"**{case}**", "", "| speed [km/h] | a_y [m/s^2] | limit, linear [m/s^2] | limit, saturating [m/s^2] | "
                  "friction use, saturating | total wear, linear [N m] | total wear, saturating [N m] | linear vs saturating | flag |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for j, V in enumerate(data["speeds"]):
            L, S = t["linear"], t["magic_formula"]
            d = t["linear_model_wear_difference"][j]
            lines.append(f"| {V * 3.6:g} | {L['lateral_acceleration'][j]:.2f} | {_fmt(L['friction_limit_lateral_acceleration'][j], '.2f')} | "
                         f"{_fmt(S['friction_limit_lateral_acceleration'][j], '.2f')} | "
                         f"{S['friction_utilisation'][j]:.2f} | {L['total_wear'][j]:.4g} | "
                         f"{S['total_wear'][j]:.4g}{'' if S['steady_state'][j] else ' (no steady state)'} | "
                         f"{'-' if d is None else f'{100 * d:+.1f} %'} | {'**> 5 %**' if t['flagged'][j] else ''} |")
        lines.append("")
    if "optimum_by_model" in data:
        lines += ["**The design under each tyre model** (each re-optimised from the study's start)", "",
                  "| tyre model | status | design | objective change [%] |", "|---|---|---|---|"]
        for model, r in data["optimum_by_model"].items():
            design = ", ".join(f"{k} = {v:.4g}" for k, v in r.get("design", {}).items())
            lines.append(f"| {model} | {r['status']} | {design or '-'} | {_fmt(r.get('objective_change_percent'), '+.2f')} |")
        lines.append("")
    if "bounds" in data:
        b = data["bounds"]
        lines += [f"**Convex bounds and the tyre model** (`{b['measure']}`, the {b['vehicle']}'s vehicle). The convex lower "
                  "bound is the linear model's: with linear tyres the slip kinematics make the per-speed problem convex, "
                  "and the bound holds for every fixed steering relation of the linearised vehicle. With saturating tyres "
                  "that problem is not convex and nothing shows the linear bound to bound the saturating model. What does: "
                  "|Fy| <= C(Fz) |alpha| for this PAC2002 file (no shifts, 0 <= Ey <= 1, Cy <= 2), so each axle's "
                  "friction work is at least F^2/C_eff (C_eff at the load transfer of each speed); minimised over the "
                  "forces that balance the path (every axle free, any steering: `optim/analyses/bound/_saturating.py`). It is "
                  "weaker than the linear bound, as it frees every axle.", "",
                  "| tyre model | bound [N m] | what it bounds | baseline [N m] | " + ("optimum [N m] | gap of the optimum |" if "optimum" in b["linear"]["objective"] else "gap of the baseline |"),
                  "|---|---|---|---|---|" + ("---|" if "optimum" in b["linear"]["objective"] else "")]
        for model, what in (("linear", f"every steering of {', '.join(b['linear']['steerable'])} (fixed or speed-dependent), linearised tyres"),
                            ("magic_formula", "every steering of any axles, saturating tyres")):
            r = b[model]
            value = r["bound"]
            objs = r["objective"]
            if value is None:  # a linear study: the bound stage's section has it
                cells = [f"{objs['baseline']:.6g}"] + ([f"{objs['optimum']:.6g}"] if "optimum" in objs else [])
                lines.append(f"| {model} | see \"Convex lower bound\" | {what} | " + " | ".join(cells) + " | see there |")
                continue
            if not np.isfinite(value):
                lines.append(f"| {model} | - | not available: {r.get('reason')} | {r['objective']['baseline']:.6g} | - |")
                continue
            last = objs.get("optimum", objs["baseline"])
            cells = [f"{objs['baseline']:.6g}"] + ([f"{objs['optimum']:.6g}"] if "optimum" in objs else [])
            lines.append(f"| {model} | {value:.6g} | {what} | " + " | ".join(cells) + f" | {100 * (last - value) / value:+.2f} % |")
        if b.get("basis") is not None:
            lines += ["", "Both bounds are built on the small-angle model, the objectives on the exact kinematics: they do "
                      "not bound these objectives (docs/kinematics.md)."]
        lines.append("")
    if "settled_claim" in data:
        lines += ["**The step response's claim under each tyre model** (its settled, steady-state wear rate; the step response "
                  "section's time history is the linear model's)", "",
                  "| tyre model | check | " + " | ".join(f"{v * 3.6:g} km/h: a_y [m/s^2], worst axle" for v in data["transient_speeds"])
                  + " | verdict |", "|---|---|" + "---|" * len(data["transient_speeds"]) + "---|"]
        for model, c in data["settled_claim"].items():
            cells = [f"{a:.2f}, {w}" if not why else "no steady state" for a, w, why in
                     zip(c["lateral_acceleration"], c["worst_axle"], c["steady_state_reason"])]
            lines.append(f"| {model} | {c['check']}: {c['value']} | " + " | ".join(cells)
                         + f" | **{'holds' if c['holds'] else 'does not hold'}** |")
        lines.append("")
    lines += ["![force-slip curves](tyres.png)", ""]
    return "\n".join(lines)
