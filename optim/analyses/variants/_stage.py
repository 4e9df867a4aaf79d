"""``variants:`` block - a base vehicle and named variants compared on the same maneuver.

The general form of the seed's sensitivity analyses (Figs. 3, 4, 6, 8): each
variant is a list of modifications of the base vehicle, each one a design
variable kind of ``optim.variables`` set to a value or scaled
(``optim.core._design.vehicle_at``, so axle loads are re-derived exactly as in an
optimisation). A variant may also be optimised: the study's design block is
solved by IPOPT on the variant vehicle, separately under each comparison.

Every case is evaluated under both comparisons at the maneuver's speeds:

- ``step_steer``: the seed's fixed steering input (``maneuver.steer_deg``);
- ``fixed_path``: the same circle for every case; radius ``variants.radius``
  [m], or ``matched``: at each speed the circle the *base* vehicle drives
  under the step steer, so the base is the same in both comparisons and only
  the variants are judged differently.

Per case and comparison the stage reports the per-axle speed-weighted wear
sums (``objective.speed_weights``), their change in % against the reference
case, and checks the claim's expectations (``expect``) - the verdict is
computed from these checks.

Every tyre model: when the vehicle's axles name a tyre file, the whole
comparison (variants, optima, matched circles, sensitivity) is redone with the
vehicle on the other tyre model (``models.axles.on_tyre_model``: linear = each
file linearised at its static load, the stiffness fixed when a variant moves
the loads; magic_formula = the file's PAC2002 formula with load transfer, the
stiffness and the peak following the loads). ``tyre_models`` holds each
model's verdict, checks and what it rests on, side by side; the rest of the
section is the study's own model.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, cast

import casadi as ca
import numpy as np

from models.axles import on_tyre_model
from models.handling import critical_speed_value, understeer_gradient
from models.maneuvers import KINDS as MANEUVER_KINDS
from models.roll import ROLL_ANGLE_RANGE, rollover
from models.roll import problems as roll_problems
from models.single_track import steady_state_step
from models.steady_state import evaluate
from models.tyres import Linear, MagicFormula
from optim.analyses.variants import _report as variants_report
from optim.analyses.variants import _verdicts as verdicts
from optim.analyses.variants._spec import VariantsSpec
from optim.core._design import vehicle_at
from optim.core._optimize import design_dict, solve_local
from optim.problem import build_problem
from optim.results import Section, StageResult
from optim.study import Variable, steady_state_problem
from optim.variables import KINDS
from optim.variables import check as variable_rules

if TYPE_CHECKING:
    from pydantic import BaseModel

    from models.vehicle import Vehicle
    from optim.analyses.variants._spec import ExpectSpec, ModificationSpec, VariantSpec
    from optim.results import SolveResult
    from optim.runtime._caches import Caches
    from optim.schema import CoreSpec
    from optim.solvers import OptimizeResult
    from optim.stages import RunContext
    from optim.study import Maneuver, Study

KEY = "variants"
BLOCK = VariantsSpec
BASE = "original"
MODELS = ("linear", "magic_formula")


# Maps stay maps where their keys are the study's own names: the block's cases, its maneuver kinds, the tyre
# models compared, the axles. A case's numbers under one kind (``kinds``) stay a map too: they are the steady-state
# outputs of ``models.steady_state`` (what the tyre model yields) with the changes against the reference beside them.
@dataclass(frozen=True)
class Check(Section):
    """One check of a case's expectation under one comparison (``optim.analyses.variants._verdicts``)."""

    case: str
    check: str  # what is expected, in words
    holds: bool
    value: str  # what was found, in words


@dataclass(frozen=True)
class VariantCase(Section):
    """One case of the block: its changes to the vehicle and its numbers under each comparison."""

    modify: list  # the block's changes, as given
    description: str
    optimise: bool  # the study's design block optimised on it
    expect: dict | list | None  # the block's expectations, as given
    kinds: dict[str, dict]  # kind -> its numbers (SI; per-axle lists n_speeds x n_axles)


@dataclass(frozen=True)
class TyreModelVerdict(Section):
    """The verdict, checks and headline numbers under one tyre model, and what they rest on."""

    verdict: str
    holds: dict[str, bool]  # kind -> the claim holds
    checks: dict[str, list[Check]]  # kind -> its checks
    radii: list[float]  # fixed_path radius [m] at each speed
    rests_on: str
    cases: dict[str, dict[str, dict]]  # case -> kind -> its headline numbers


@dataclass(frozen=True, kw_only=True)
class SensitivityRow(Section):
    """The verdict at one value of the swept preset number (``scale`` or ``value``, as the block moves it)."""

    verdict_by_tyre_model: dict[str, str]
    scale: float | None = None
    value: float | None = None
    holds: dict[str, bool]
    verdict: str
    focus_axle_wear: dict[str, list[float]]  # kind -> the focus case's per-axle wear
    focus_change_percent: dict[str, list[float]]
    focus_design: dict[str, dict[str, float]]  # kind -> its optimised design (label -> value), {} if not optimised
    failed: dict[str, list[str]]  # kind -> the checks that failed
    OPTIONAL = ("scale", "value")


@dataclass(frozen=True)
class VariantsSensitivity(Section):
    """The verdict's sensitivity to one preset number swept over values."""

    modify: dict  # the change swept, as the block gives it
    key: str  # "scale" or "value"
    label: str
    focus: str  # the case whose numbers are shown
    rows: list[SensitivityRow]


@dataclass(frozen=True)
class VariantsSection(Section):
    """results.json ``variants``: every case under every comparison with the study's own tyre model, the
    checks of the claim and the verdict; ``tyre_models``: each tyre model's verdict, checks, cases and what
    it rests on, side by side (SI; per-axle lists n_speeds x n_axles)."""

    radii: list[float]  # fixed_path radius [m] at each speed
    reference: str  # the case the changes are against
    cases: dict[str, VariantCase]  # name -> the case
    checks: dict[str, list[Check]]  # kind -> its checks
    holds: dict[str, bool]  # kind -> the claim holds
    verdict: str
    tyre_models: dict[str, TyreModelVerdict]  # model -> its verdict, the study's own first
    claim: str
    finding: str
    note: str
    kinds: list[str]
    axles: list[str]
    speeds: list[float]  # m/s
    steer: float | None  # rad, the step steer's input
    sensitivity: VariantsSensitivity | None  # the sweep of a preset number, each value's verdict per tyre model
    reason: list[str]  # the computed explanation, sentence by sentence


SECTION = VariantsSection


def applies(study: Study) -> bool:
    return study.block(KEY) is not None


def _plain(model: BaseModel | list | None) -> Any:  # noqa: ANN401  # a case's block as results.json holds it: a dict, a list of them or None
    """A modification or expectation as results.json holds it (the study's keys, unset ones left out)."""
    if model is None:
        return None
    if isinstance(model, list):
        return [_plain(m) for m in model]
    return model.model_dump(mode="json", exclude_none=True)


# ---------------------------------------------------------------- vehicles
def modified_vehicle(base: Vehicle, mods: list[dict]) -> Vehicle:
    """The base ``Vehicle`` with ``mods`` (dicts: name, axle, value | scale) applied in order."""
    if not mods:
        return base
    variables = tuple(Variable(m["name"], m.get("axle"), (-math.inf, math.inf)) for m in mods)
    values = [m["value"] if m.get("value") is not None else m["scale"] * KINDS[m["name"]].baseline(base, m.get("axle"))
              for m in mods]
    return vehicle_at(base, variables, values)


def describe(mods: list[dict]) -> str:
    out = []
    for m in mods:
        what = m["name"] + (f"[{m['axle']}]" if m.get("axle") else "")
        unit = KINDS[m["name"]].UNIT
        if m.get("scale") is not None:
            out.append(f"{what} x {m['scale']:g}")
        else:
            out.append(f"{what} = {m['value']:g}" + (f" {unit}" if unit != "-" else ""))
    return ", ".join(out) or "-"


def matched_radii(vehicle: Vehicle, maneuver: Maneuver) -> list[float]:
    """Radius [m] at each speed of the circle ``vehicle`` drives under the step steer: V / omega
    (on its own tyres: the saturating steady state for a Magic Formula vehicle)."""
    if vehicle.tyre_setup().closed_form:
        p = vehicle.params()
        return [v / float(steady_state_step(p, v, maneuver.steer)[1]) for v in maneuver.speeds]

    out = evaluate(vehicle.params(), "step_steer", ca.DM.ones(1, len(maneuver.speeds)) * maneuver.steer,
                   maneuver.speeds, 1.0, 1.0, vehicle.tyre_setup())
    return [v / float(w) for v, w in zip(maneuver.speeds, np.array(out["yaw_rate"]).ravel())]


def model_of(vehicle: Vehicle) -> str:
    """The tyre model a vehicle runs on: magic_formula when every axle does, else linear."""
    return "magic_formula" if all(isinstance(a.tyre, MagicFormula) for a in vehicle.axles) else "linear"


def tyre_models(vehicle: Vehicle) -> list[str]:
    """The vehicle's own model first, then the other when every axle names a tyre file."""
    own = model_of(vehicle)
    has_file = all(isinstance(a.tyre, MagicFormula) or (isinstance(a.tyre, Linear) and a.tyre.saturating is not None)
                   for a in vehicle.axles)
    return [own] + ([m for m in MODELS if m != own] if has_file else [])


def on_model(vehicle: Vehicle, model: str) -> Vehicle:
    """``vehicle`` on tyre ``model``; the vehicle itself when it already runs on it (numbers kept bit for bit)."""
    return vehicle if model_of(vehicle) == model else on_tyre_model(vehicle, model)


def kind_values(kind: str, maneuver: Maneuver, radii: list[float]) -> list[float]:
    """The maneuver parameter at each speed: steering input [rad] or path radius [m]."""
    if MANEUVER_KINDS[kind].FIELD == "radius":  # a path: the study's circle, or the matched circles
        return list(radii)
    return [getattr(maneuver, MANEUVER_KINDS[kind].FIELD)] * len(maneuver.speeds)


def optimise(study: Study, vehicle: Vehicle, kind: str, values: list[float],
             caches: Caches | None = None) -> tuple[Vehicle, dict, OptimizeResult]:
    """IPOPT optimum of the study's design block on ``vehicle`` under ``kind`` -> (vehicle, design, result);
    ``caches`` (``optim.runtime._caches``): the owner whose solvers the cases of one structure share (None: its own)."""

    value = ca.DM(values).T  # one maneuver parameter per speed
    man = replace(study.maneuver, kind=kind, **{MANEUVER_KINDS[kind].FIELD: value})
    problem = build_problem(replace(study, vehicle=vehicle, maneuver=man), caches=caches)
    result = solve_local(problem)
    return vehicle_at(vehicle, study.variables, result.x), design_dict(problem, result.x), result


def evaluate_case(vehicle: Vehicle, kind: str, values: list[float], maneuver: Maneuver, weights: list[float]) -> dict:
    """Steady-state outputs of one vehicle under one comparison (SI; per-axle lists n_speeds x n_axles)."""

    out = evaluate(vehicle.params(), kind, ca.DM(values).T, maneuver.speeds, maneuver.abrasion, maneuver.distance, vehicle.tyre_setup())
    wear = np.array(out["wear"]).T
    num = {k: np.array(out[k], float) for k in ("residual", "existence_margin", "lift_margin", "friction_utilisation")}
    return {
        "steady_state_reason": [steady_state_problem(num, j) for j in range(len(maneuver.speeds))],
        "friction_utilisation": num["friction_utilisation"].ravel().tolist(),
        "steer": np.array(out["steer"]).ravel().tolist(),
        "lateral_acceleration": np.array(out["lateral_acceleration"]).ravel().tolist(),
        "slip_angles": np.array(out["slip_angles"]).T.tolist(),
        "wear": wear.tolist(),
        "axle_wear": (np.asarray(weights) @ wear).tolist(),
        "understeer_gradient": float(understeer_gradient(vehicle.params())),
        "loads": [a.load for a in vehicle.axles],
        "x": [a.x for a in vehicle.axles],
        "steer_gains": [a.steer for a in vehicle.axles],
        **rollover_of(vehicle),
    }


def rollover_of(vehicle: Vehicle) -> dict:
    """The case's static rollover threshold (``models.roll.rollover``; nothing on a rigid body):
    ``srt`` [g], the roll angle there [rad] and whether it lies in the small-angle model's range."""
    roll = vehicle.roll_setup()
    if roll is None:
        return {}
    r = rollover([a.load for a in vehicle.axles], vehicle.mass, roll)
    return {"rollover": {"srt": float(r.srt_g), "roll_angle_at_srt": float(r.roll_angle), "reason": r.reason,
                         "roll_angle_within_range": bool(abs(r.roll_angle) <= ROLL_ANGLE_RANGE)}}


# ---------------------------------------------------------------- the comparison
def _expectations(expect: ExpectSpec | list[ExpectSpec] | None) -> list[ExpectSpec]:
    """The typed expectations (``ExpectSpec``) of a case as a list."""
    if expect is None:
        return []
    return list(expect) if isinstance(expect, list) else [expect]


def cases_of(block: VariantsSpec) -> list[tuple[str, list[dict], bool, list[ExpectSpec]]]:
    """[(name, modifications, optimise, expect)] with the base first: modifications as dicts, expectations
    as the typed ``ExpectSpec`` list of the study (empty: nothing to check)."""
    out: list[tuple[str, list[dict], bool, list[ExpectSpec]]] = [(BASE, [], block.base_optimise, _expectations(block.base_expect))]
    for item in block.items:
        out.append((item.name, _plain(item.modify), item.optimise, _expectations(item.expect)))
    return out


def compare(study: Study, base_vehicle: Vehicle, block: VariantsSpec, caches: Caches | None = None) -> dict:
    """Every case under every kind, the changes against the reference and the checks (``caches``: ``optimise``'s)."""
    man = study.maneuver
    weights = list(study.objective.speed_weights)
    names = base_vehicle.axle_names
    if block.radius == "matched":
        radii = matched_radii(base_vehicle, man)
    else:
        radii = [float(block.radius)] * len(man.speeds)
    cases, checked = {}, {}
    for name, mods, opt, expect in cases_of(block):
        veh0 = modified_vehicle(base_vehicle, mods)
        entry: dict[str, Any] = {"modify": mods, "description": describe(mods), "optimise": opt,
                 "expect": None if not expect else _plain(expect if len(expect) > 1 else expect[0]), "kinds": {}}
        checked[name] = expect
        for kind in block.kinds:
            values = kind_values(kind, man, radii)
            veh, extra = veh0, {}
            if opt:
                veh, design, result = optimise(study, veh0, kind, values, caches)
                extra = {"design": design, "solver_status": result.status, "solver_success": result.success,
                         "design_original": {v.label: KINDS[v.kind].baseline(veh0, v.axle) for v in study.variables},
                         "active_bounds": [a.to_dict() for a in result.active_bounds]}
            case = evaluate_case(veh, kind, values, man, weights)
            if opt:  # the optimum against the same case at its original design, for the verdict's reasons
                orig = evaluate_case(veh0, kind, values, man, weights)
                ay, ay0 = np.array(case["lateral_acceleration"]), np.array(orig["lateral_acceleration"])
                extra["lateral_acceleration_change_from_original_percent"] = float(100.0 * np.mean(ay / ay0 - 1.0))
                extra["total_change_from_original_percent"] = 100.0 * (sum(case["axle_wear"]) / sum(orig["axle_wear"]) - 1.0)
            entry["kinds"][kind] = {**case, **extra}
        cases[name] = entry
    ref = block.reference or BASE
    for entry in cases.values():
        for kind, r in entry["kinds"].items():
            b = cases[ref]["kinds"][kind]
            r["reference_axle_wear"] = b["axle_wear"]
            r["axle_wear_change_percent"] = [100.0 * (w - w0) / w0 for w, w0 in zip(r["axle_wear"], b["axle_wear"])]
            r["total_change_percent"] = 100.0 * (sum(r["axle_wear"]) - sum(b["axle_wear"])) / sum(b["axle_wear"])
            ay, ay0 = np.array(r["lateral_acceleration"]), np.array(b["lateral_acceleration"])
            r["lateral_acceleration_change_percent"] = float(100.0 * np.mean(ay / ay0 - 1.0))
    checks: dict[str, list[dict]] = {kind: [] for kind in block.kinds}
    saturating = not base_vehicle.tyre_setup().closed_form
    for name, entry in cases.items():
        for kind in block.kinds:
            found = verdicts.check(checked[name], name, entry["kinds"][kind], names, man.speeds)
            if entry["kinds"][kind].get("solver_success") is False:  # an optimum that was not found is no evidence
                status = entry["kinds"][kind]["solver_status"]
                found = [{**c, "holds": False, "value": f"the optimisation did not converge ({status})"} for c in found]
            if saturating:  # a saturating tyre's numbers past its steady state (the case's or the reference's) are no evidence
                r, b = entry["kinds"][kind], cases[ref]["kinds"][kind]
                reasons = [w or (f"the reference `{ref}`: {w0}" if w0 else None)
                           for w, w0 in zip(r["steady_state_reason"], b["steady_state_reason"])]
                found = verdicts.without_steady_state(found, {"steady_state_reason": reasons}, man.speeds)
            checks[kind] += found
    holds = {kind: all(c["holds"] for c in cs) for kind, cs in checks.items()}
    return {"radii": radii, "reference": ref, "cases": cases, "checks": checks, "holds": holds,
            "verdict": verdicts.overall(holds)}


def sensitivity(study: Study, block: VariantsSpec, caches: Caches | None = None) -> dict | None:
    sens = block.sensitivity
    if sens is None:
        return None
    mod = _plain(sens.modify)
    key = "scale" if mod.get("scale") is not None else "value"
    focus = sens.focus or next((n for n, _, _, e in cases_of(block) if e), BASE)
    rows = []
    for v in sens.values:
        m = {"name": mod["name"], "axle": mod.get("axle"), key: v}
        base = modified_vehicle(study.vehicle, [m])
        res = compare(study, base, block, caches)
        others = {model: compare(study, on_model(base, model), block, caches) for model in tyre_models(study.vehicle)[1:]}
        rows.append({
            "verdict_by_tyre_model": {model_of(study.vehicle): res["verdict"], **{k: r["verdict"] for k, r in others.items()}},
            key: v,
            "holds": res["holds"],
            "verdict": res["verdict"],
            "focus_axle_wear": {k: res["cases"][focus]["kinds"][k]["axle_wear"] for k in block.kinds},
            "focus_change_percent": {k: res["cases"][focus]["kinds"][k]["axle_wear_change_percent"] for k in block.kinds},
            "focus_design": {k: res["cases"][focus]["kinds"][k].get("design", {}) for k in block.kinds},
            "failed": {k: [f"{c['case']}: {c['check']}" for c in cs if not c["holds"]] for k, cs in res["checks"].items()},
        })
    return {"modify": mod, "key": key, "label": sens.label or describe([mod]), "focus": focus, "rows": rows}


# ---------------------------------------------------------------- stage
def rests_on(study: Study, vehicle: Vehicle, model: str, result: dict) -> str:
    """What a verdict rests on, in words: preset, loads, CG height, tyres and the two comparisons."""
    loads = " / ".join(f"{a.load / 9.81 / 1000:.2f}".rstrip("0").rstrip(".") for a in vehicle.axles)
    behind = [a.tyre.saturating if isinstance(a.tyre, Linear) else a.tyre for a in vehicle.axles]  # a linearised tyre's file
    files = sorted({(t.file if isinstance(t, MagicFormula) else None) or "a tyre file" for t in behind if t is not None})
    tyres = (f"linear tyres (`{'`, `'.join(files)}` linearised at each static load; the stiffness stays when a variant moves the loads)"
             if model == "linear" else
             f"Magic Formula tyres (`{'`, `'.join(files)}`: PAC2002, stiffness and peak follow the loads"
             + (f", lateral load transfer with CG height {vehicle.cg_height:g} m)" if vehicle.cg_height > 0 else ", no load transfer: CG height 0)"))
    man = study.maneuver
    parts = [f"preset `{study.vehicle.name}`: axle loads {loads} t", tyres]
    if man.steer is not None:
        parts.append(f"`step_steer`: the same {math.degrees(man.steer):g} deg steering input for every case")
    r = result["radii"]
    if max(r) - min(r) < 1e-9 * max(r):
        parts.append(f"`fixed_path`: a {r[0]:g} m circle")
    else:
        parts.append(f"`fixed_path`: the original's step-steer circle at each speed ({min(r):.0f}-{max(r):.0f} m)")
    parts.append(f"changes against `{result['reference']}`")
    return "; ".join(parts)


def by_tyre_model(study: Study, block: VariantsSpec, own: dict, caches: Caches | None = None) -> dict:
    """Each tyre model's verdict, checks, cases and what it rests on (the study's own model: ``own``)."""
    out = {}
    for model in tyre_models(study.vehicle):
        vehicle = on_model(study.vehicle, model)
        res = own if model == model_of(study.vehicle) else compare(study, vehicle, block, caches)
        cases = {}
        for name, entry in res["cases"].items():
            cases[name] = {kind: {k: r[k] for k in ("design", "solver_status", "total_change_percent", "axle_wear",
                                                     "axle_wear_change_percent", "lateral_acceleration_change_percent",
                                                     "steady_state_reason") if k in r}
                           for kind, r in entry["kinds"].items()}
        out[model] = {"verdict": res["verdict"], "holds": res["holds"], "checks": res["checks"], "radii": res["radii"],
                      "rests_on": rests_on(study, vehicle, model, res), "cases": cases}
    return out


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    block: VariantsSpec = study.block(KEY)
    data = compare(study, study.vehicle, block, ctx.caches)
    data["tyre_models"] = by_tyre_model(study, block, data, ctx.caches)
    data.update({"claim": block.claim, "finding": block.finding, "note": block.note,
                 "kinds": list(block.kinds), "axles": study.vehicle.axle_names,
                 "speeds": list(study.maneuver.speeds), "steer": study.maneuver.steer})
    data["sensitivity"] = sensitivity(study, block, ctx.caches)
    data["reason"] = verdicts.reason(data)
    section = VariantsSection.from_dict(data)  # the typed section of what the engine computed
    return StageResult(KEY, headline=True, data=section, markdown=variants_report.markdown(section, study.name),
                       figures=variants_report.figures(section, study.name))


# ---------------------------------------------------------------- semantic checks (called by optim.pipeline)
Problems = list[tuple[tuple, str]]  # (dotted location, message)


def _mod_problems(m: ModificationSpec, loc: tuple, vehicle: Vehicle) -> Problems:
    """A modification against the kind's own rules (a bound problem is the value's)."""
    return [(loc + ("value" if where == "bounds" else where,), msg)
            for where, msg in variable_rules(m.name, m.axle, vehicle, lower=m.value, scale=m.scale)]


def _expect_problems(e: ExpectSpec | list[ExpectSpec] | None, loc: tuple, names: list[str]) -> Problems:
    """Every axle an expectation names is one of the vehicle's."""
    if e is None:
        return []
    if isinstance(e, list):
        return [p for k, ek in enumerate(e) for p in _expect_problems(ek, loc + (k,), names)]
    return [(loc, f"no axle '{a}' (axles: {', '.join(names)})")
            for a in ([e.worst_axle] if e.worst_axle else []) + list(e.axles or []) if a not in names]


def _item_problems(item: VariantSpec, loc: tuple, seen: set[str], vehicle: Vehicle, has_design: bool) -> Problems:
    """One variant: a name of its own, valid modifications and expectations, optimise only with a design block."""
    errors: Problems = []
    if item.name in seen:
        errors.append((loc + ("name",), f"variant name '{item.name}' is used twice (or is the base's name '{BASE}')"))
    for j, m in enumerate(item.modify):
        errors += _mod_problems(m, loc + ("modify", j), vehicle)
    errors += _expect_problems(item.expect, loc + ("expect",), vehicle.axle_names)
    if item.optimise and not has_design:
        errors.append((loc + ("optimise",), "optimise needs a design block"))
    expects = item.expect if isinstance(item.expect, list) else [item.expect] if item.expect else []
    if any(e.optimum for e in expects) and not item.optimise:
        errors.append((loc + ("expect", "optimum"), "expect.optimum needs optimise: true"))
    return errors


def _block_problems(block: VariantsSpec, vehicle: Vehicle, maneuver: Maneuver, has_design: bool) -> Problems:
    """The block's own rules: names, references to cases and axles, what each comparison needs."""
    loc0 = ("variants",)
    errors = _expect_problems(block.base_expect, loc0 + ("base_expect",), vehicle.axle_names)
    seen = {BASE}
    for i, item in enumerate(block.items):
        errors += _item_problems(item, loc0 + ("items", i), seen, vehicle, has_design)
        seen.add(item.name)
    if block.base_optimise and not has_design:
        errors.append((loc0 + ("base_optimise",), "base_optimise needs a design block"))
    if block.reference is not None and block.reference not in seen:
        errors.append((loc0 + ("reference",), f"no case '{block.reference}' (cases: {', '.join(sorted(seen))})"))
    if maneuver.steer is None and ("step_steer" in block.kinds or block.radius == "matched"):
        errors.append((loc0 + ("kinds",), "step_steer (and radius: matched) need maneuver.steer_deg"))
    if block.sensitivity is not None:
        errors += _mod_problems(block.sensitivity.modify, loc0 + ("sensitivity", "modify"), vehicle)
        if block.sensitivity.focus is not None and block.sensitivity.focus not in seen:
            errors.append((loc0 + ("sensitivity", "focus"), f"no case '{block.sensitivity.focus}'"))
    return errors


def _steady_state_problems(block: VariantsSpec, vehicle: Vehicle, maneuver: Maneuver) -> Problems:
    """Every case (each sensitivity value's too) below its critical speed, with positive loads and a roll model
    that still holds."""
    loc0 = ("variants",)
    errors: Problems = []
    bases: list[tuple[tuple, Vehicle]] = [(loc0, vehicle)]
    if block.sensitivity is not None:
        m = block.sensitivity.modify.model_dump()
        key = "scale" if m.get("scale") is not None else "value"
        for k, v in enumerate(block.sensitivity.values):
            bases.append((loc0 + ("sensitivity", "values", k), modified_vehicle(vehicle, [{**m, key: v}])))
    for loc_b, base in bases:
        for i, item in enumerate([None] + list(block.items)):
            mods = [m.model_dump() for m in item.modify] if item else []
            veh = modified_vehicle(base, mods)
            where = loc_b if item is None or loc_b != loc0 else loc0 + ("items", i - 1)
            name = item.name if item else BASE
            v_crit = critical_speed_value(veh.params())
            if max(maneuver.speeds) >= v_crit:
                at = (f" (at sensitivity value {block.sensitivity.values[loc_b[-1]]:g})"  # type: ignore[union-attr]  # a sweep's base
                      if loc_b != loc0 else "")
                errors.append((where, f"case '{name}'{at}: top speed {max(maneuver.speeds) * 3.6:g} km/h "
                                      f"is at or above its critical speed {v_crit * 3.6:.1f} km/h"))
            if min(a.load for a in veh.axles) <= 0:
                errors.append((loc0, f"case '{name}': an axle load is not positive"))
            elif mods:  # the roll model of the modified vehicle (roll stiffness, loads) must still hold
                errors += [(where, f"case '{name}': {msg}") for _, _, msg in roll_problems(veh)]
    return errors


def check(study: Study) -> list:
    """(dotted location, message) for every problem of the ``variants`` block: the block's own rules first,
    then (when they hold) a steady state for every case."""
    spec = cast("CoreSpec", study.config)  # a loaded study's
    block: VariantsSpec = spec.variants  # type: ignore[attr-defined]  # the registry's study schema has it
    errors = _block_problems(block, study.vehicle, study.maneuver, spec.design is not None)
    return errors or _steady_state_problems(block, study.vehicle, study.maneuver)
