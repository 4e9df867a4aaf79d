"""Study file or dict -> validated core ``Study`` (the only place that reads YAML).

Every problem found is reported at once, each as ``file:line: dotted.path: what`` (for a
dict: ``<dict>: dotted.path: what``). The optional blocks' own checks run in
``optim.pipeline.load_study``, which is the loader to call.
"""
from __future__ import annotations

import difflib
import hashlib
import json
import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from pydantic import BaseModel, ValidationError

from models import nonlinear
from models.axles import on_tyre_model, reference_x, with_static_stiffness
from models.handling import critical_speed_value
from models.maneuvers import KINDS as MANEUVER_KINDS
from models.presets import PRESETS, REAL_VEHICLES
from models.roll import problems as roll_problems
from models.steady_state import vehicle_outputs
from models.turning import geometry_of, tightest_radius
from models.tyres import Linear
from models.vehicle import ROLL_KEYS, Axle, Body, Vehicle, equilibrium_residual, lift_axles, load_centre, two_axle_loads
from optim.core._steering_lock import circle_refusals, has_lock
from optim.core._tread import geometry, mass_per_tyre
from optim.inputs import _limits as limits
from optim.inputs._errors import StudyError, key_path
from optim.inputs._tyre_files import load_tyre
from optim.metrics import needs_geometry
from optim.metrics import vehicle_problem as metric_vehicle_problem
from optim.routes._spec import TyresSpec
from optim.schema import CompareSpec, CoreSpec, DesignSpec, SolverSpec, VehicleSpec
from optim.variables import check as variable_rules
from optim.variables._roll_stiffness import design_problems as roll_design_problems

if TYPE_CHECKING:
    from collections.abc import Sequence

    from models.tyres import MagicFormula
    from optim.schema import AxleOverride, AxleSpec, TyreSpec, VariableSpec

DICT_SOURCE = "<dict>"  # how messages name a study given as a dict

LOAD_TOLERANCE = 1e-6  # relative, vertical and pitch equilibrium
Problems = list[tuple[tuple, str]]  # (location: the key's path, message), as the checks below collect them


@dataclass(frozen=True)
class Maneuver:
    """Resolved maneuver, SI: ``speeds`` [m/s], ``steer`` [rad], ``radius`` [m]."""

    kind: str
    speeds: tuple[float, ...]
    steer: float | None
    radius: float | None
    distance: float = 1.0
    abrasion: float = 1.0
    curvature: tuple[float, ...] | None = None  # 1/m at each speed (kind route: its equivalent stations)
    route: dict | None = None  # kind route: the routes and stations the speeds stand for (optim.routes._kind)

    @property
    def value(self) -> float:
        return getattr(self, MANEUVER_KINDS[self.kind].FIELD)

    def with_kind(self, kind: str) -> Maneuver:
        return replace(self, kind=kind)

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "speeds": list(self.speeds),
            "steer": self.steer,
            "radius": self.radius,
            "distance": self.distance,
            "abrasion": self.abrasion,
            **({"curvature": list(self.curvature), "route": self.route} if self.curvature is not None else {}),
        }

    @classmethod
    def from_dict(cls, d: dict) -> Maneuver:
        """Read back from what ``to_dict`` (results.json's ``maneuver``) holds."""
        curvature = d.get("curvature")
        return cls(kind=d["kind"], speeds=tuple(d["speeds"]), steer=d["steer"], radius=d["radius"],
                   distance=d["distance"], abrasion=d["abrasion"],
                   curvature=None if curvature is None else tuple(curvature), route=d.get("route"))


@dataclass(frozen=True)
class Variable:
    kind: str
    axle: str | None
    bounds: tuple[float, float]
    initial: float | None = None

    @property
    def label(self) -> str:
        return f"{self.kind}[{self.axle}]" if self.axle else self.kind


@dataclass(frozen=True)
class Constraint:
    metric: str
    speed: float | None = None  # m/s, for yaw_rate_gain
    min: float | None = None
    max: float | None = None
    max_rel_change: float | None = None

    @property
    def label(self) -> str:
        return f"{self.metric}@{self.speed * 3.6:g}km/h" if self.speed else self.metric


@dataclass(frozen=True)
class Objective:
    measure: str
    axles: tuple[int, ...]
    speed_weights: tuple[float, ...]
    tyres: tuple[float, ...] = ()  # per axle: tyres (the per-tyre and tread measures, optim.objectives)
    tread_mass: tuple[float, ...] = ()  # per axle: usable tread of one tyre [kg] (optim.core._tread)


@dataclass(frozen=True)
class Study:
    name: str
    description: str
    vehicle: Vehicle
    maneuver: Maneuver
    objective: Objective
    variables: tuple[Variable, ...] = ()
    constraints: tuple[Constraint, ...] = ()
    solver: SolverSpec = field(default_factory=SolverSpec)
    compare: CompareSpec | None = None
    source: dict = field(default_factory=dict)  # path (None for a dict) and sha256 of the input
    spec: dict = field(default_factory=dict)  # the validated input as plain JSON (study_resolved.json)
    config: CoreSpec | None = None  # the validated input, typed (the registry's StudySpec): each stage reads its block here
    resumable: dict = field(default_factory=dict)  # block -> keys a resume may change (its stage's, optim.runtime._fingerprint)

    # Any: each block's model is its stage's (optim.stages.registry), known from the key at run time only
    def block(self, key: str) -> Any:  # noqa: ANN401
        """The validated block ``key`` (a pydantic model of ``optim.schema``), or None when absent."""
        return getattr(self.config, key, None)

    @property
    def folder(self) -> Path:
        """Where files named in a block are found: the study file's folder (a dict: the working folder)."""
        path = self.source.get("path")
        return Path(path).parent if path else Path(".")


# ---------------------------------------------------------------- YAML with lines (optim.inputs._safe_yaml)
def _line_of(lines: dict, loc: Sequence[str | int]) -> int | None:
    loc = tuple(loc)
    while loc:
        if loc in lines:
            return lines[loc]
        loc = loc[:-1]
    return lines.get(())


def load_yaml(path: Path) -> tuple[dict, dict]:
    """Safe-load the study file: (data, line index). Raises StudyError (bounded: see ``optim.inputs._safe_yaml``)."""
    from optim.inputs._safe_yaml import load_yaml as safe_load  # lazy: optim.inputs._safe_yaml (yaml) costs 18 ms at start-up

    return safe_load(path)


# ---------------------------------------------------------------- validation
def _known_keys(model_cls: type[BaseModel] | None, loc: Sequence[str | int]) -> list[str]:
    """Field names allowed at ``loc`` for a "did you mean" hint."""
    cls = model_cls
    for part in loc[:-1]:
        if isinstance(part, int) or cls is None:
            continue
        fld = cls.model_fields.get(part)
        if fld is None:  # a mapping's key (e.g. an axle name in axle_overrides): same model below it
            continue
        cls = _model_in(fld.annotation)
    return list(cls.model_fields) if cls is not None else []


def _model_in(annotation: object) -> type[BaseModel] | None:
    stack = [annotation]
    while stack:
        a = stack.pop()
        if isinstance(a, type) and issubclass(a, BaseModel):
            return a
        stack.extend(getattr(a, "__args__", ()))
    return None


_YAML11_FLOAT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


def _yaml11_hint(value: object) -> str:
    """PyYAML (YAML 1.1) reads ``1.1e5`` as a string: it wants a sign in the exponent. Say so."""
    if isinstance(value, str) and _YAML11_FLOAT.fullmatch(value.strip()):
        return ("; a number in exponent form arrives as a string when the file is read with PyYAML (YAML 1.1): "
                "pass the file's path to load_study instead, or write 1.1e+5 or 110000.0")
    return ""


def _pydantic_messages(exc: ValidationError, path: str, lines: dict, schema: type[BaseModel]) -> list[str]:
    out = []
    for err in exc.errors():
        loc = [p for p in err["loc"] if not (isinstance(p, str) and ("[" in p or p in ("function-after",)))]
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            hint = difflib.get_close_matches(str(loc[-1]), _known_keys(schema, loc), n=1)
            msg = f"unknown key '{loc[-1]}'" + (f" (did you mean '{hint[0]}'?)" if hint else "")
        elif err["type"] == "missing":
            msg = f"missing required key '{loc[-1]}'"
        elif "input" in err and err["type"].endswith(("_type", "_parsing")):
            msg = f"{msg} (got {err['input']!r})" + _yaml11_hint(err["input"])
        line = _line_of(lines, loc)
        out.append(f"{path}:{line}: {key_path(tuple(loc))}: {msg}" if line else f"{path}: {key_path(tuple(loc))}: {msg}")
    return sorted(set(out), key=out.index)


def _axle_tyre(tyre_spec: TyreSpec, loc: tuple, study_dir: Path, errors: Problems) -> MagicFormula | Linear | None:
    """The tyre model of an axle's ``tyre: {file, model}`` (None, recorded in errors, if unreadable)."""
    try:
        mf = load_tyre(tyre_spec.file, study_dir)
    except ValueError as exc:
        errors.append(((*loc, "tyre", "file"), str(exc)))
        return None
    return mf if tyre_spec.model == "magic_formula" else Linear(1.0, mf.friction_coefficient(), saturating=mf)


def _tyre_fields(a: AxleSpec | AxleOverride, loc: tuple, study_dir: Path, errors: Problems) -> dict:
    """The Axle fields of a spec or override's tyre keys (only those given)."""
    out = {k: getattr(a, k) for k in ("tyres", "track_width", "mu", "roll_stiffness_share", "ackermann", "twin_spacing", "max_steer_deg",
                                      *ROLL_KEYS) if getattr(a, k) is not None}
    if a.tyre is not None:
        tyre = _axle_tyre(a.tyre, loc, study_dir, errors)
        if tyre is not None:
            out["tyre"] = tyre
    elif a.cornering_stiffness is not None:
        out["tyre"] = None  # a given stiffness replaces any tyre file
    return out


def default_kinematics(preset: str | None, kind: str | None) -> str:
    """``exact`` for a preset that is a real vehicle (``models.presets.REAL_VEHICLES``), ``small_angle``
    for the seed paper's idealised presets and vehicles given axle by axle, and under maneuver kind
    route (whose equivalent stations are exact only on the small-angle model; ``kinematics: exact`` there
    solves every distinct curved station instead, ``optim.routes._kind``)."""
    return "exact" if preset in REAL_VEHICLES and kind != "route" else "small_angle"


def _resolve_vehicle(v: VehicleSpec, errors: Problems, study_dir: Path = Path("."), kind: str | None = None) -> Vehicle | None:
    if v.preset is not None:
        if v.preset not in PRESETS:
            errors.append((("vehicle", "preset"), f"unknown preset '{v.preset}' (choose from {', '.join(PRESETS)})"))
            return None
        base = PRESETS[v.preset]()
        axles = list(base.axles)
        for name, ov in (v.axle_overrides or {}).items():
            if name not in base.axle_names:
                errors.append((("vehicle", "axle_overrides", name), f"no axle '{name}' in preset (axles: {', '.join(base.axle_names)})"))
                continue
            i = base.index(name)
            given = {k: val for k, val in ov.model_dump().items() if val is not None and k in ("x", "cornering_stiffness", "steer", "load")}
            axles[i] = replace(axles[i], **given, **_tyre_fields(ov, ("vehicle", "axle_overrides", name), study_dir, errors))
        mass = v.mass or base.mass
        vehicle = replace(
            base,
            mass=mass,
            yaw_inertia=v.yaw_inertia or base.yaw_inertia,
            reference_load=v.reference_load or base.reference_load,
            axles=tuple(axles),
            cg_height=base.cg_height if v.cg_height is None else v.cg_height,
            load_transfer=v.load_transfer or base.load_transfer,
        )
        if not _x_ordered([a.x for a in axles], ("vehicle", "axle_overrides"), errors):
            return None
        if len(axles) == 2 and not any(ov.load for ov in (v.axle_overrides or {}).values()):
            # two axles: loads follow from statics after any mass or position override
            vehicle = vehicle.with_axles(load=two_axle_loads(mass, axles[0].x, axles[1].x))
    else:
        # without a preset the vehicle gives mass, yaw_inertia and axles (VehicleSpec._complete)
        specs = cast("list[AxleSpec]", v.axles)
        if len(specs) < 2:
            errors.append((("vehicle", "axles"), f"a vehicle needs at least two axles (got {len(specs)})"))
            return None
        names = [a.name for a in specs]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            errors.append((("vehicle", "axles"), f"axle names must be unique (repeated: {', '.join(dup)})"))
        if not _x_ordered([a.x for a in specs], ("vehicle", "axles"), errors):
            return None  # loads from statics and every later check divide by axle spacings
        loads = [a.load for a in specs]
        if len(specs) == 2 and all(ld is None for ld in loads):
            loads = list(two_axle_loads(cast(float, v.mass), specs[0].x, specs[1].x))
        elif any(ld is None for ld in loads):
            for i, a in enumerate(specs):
                if a.load is None:
                    errors.append((("vehicle", "axles", i, "load"), f"axle '{a.name}': load is required for vehicles with more than two axles"))
            return None
        # every load given, or both from the statics (above)
        built = tuple(Axle(a.name, a.x, a.cornering_stiffness or 1.0, cast(float, ld), a.steer,
                           **_tyre_fields(a, ("vehicle", "axles", i), study_dir, errors))
                      for i, (a, ld) in enumerate(zip(specs, loads)))
        vehicle = Vehicle(mass=cast(float, v.mass), yaw_inertia=cast(float, v.yaw_inertia), axles=built, reference_load=v.reference_load, name="custom",
                          cg_height=v.cg_height or 0.0, load_transfer=v.load_transfer)
    lifted = _lifted(vehicle, v, errors)
    if lifted is None:
        return None
    vehicle = lifted
    model = v.model or "single_track"
    kinematics = v.kinematics or ("exact" if model == "two_track" else default_kinematics(v.preset, kind))
    if v.body is not None:
        vehicle = replace(vehicle, body=Body(v.body.length, v.body.width, v.body.front_overhang))
    vehicle = replace(with_static_stiffness(vehicle), kinematics=kinematics, model=model,
                      ackermann_reference_x=v.ackermann_reference_x)
    if v.tyre_model is not None:
        try:
            vehicle = on_tyre_model(vehicle, v.tyre_model)
        except ValueError as exc:
            errors.append((("vehicle", "tyre_model"), str(exc)))
    _check_vehicle(vehicle, errors)
    _check_tyres(vehicle, errors, preset=v.preset is not None)
    _check_two_track(vehicle, v, errors)
    _check_body(vehicle, errors)
    return vehicle


def _lifted(vehicle: Vehicle, v: VehicleSpec, errors: Problems) -> Vehicle | None:
    """The vehicle on the axles that touch the road (``lifted: true`` on an axle or its override); None when
    the lifted axles leave no statics (fewer than two axles, the CG outside them, a load not positive)."""
    if v.preset is not None:
        names = [n for n, ov in (v.axle_overrides or {}).items() if ov.lifted]
        loc = ("vehicle", "axle_overrides")
    else:
        names = [a.name for a in cast("list[AxleSpec]", v.axles) if a.lifted]  # given without a preset (VehicleSpec)
        loc = ("vehicle", "axles")
    if not names:
        return vehicle
    return lift_or_refuse(vehicle, names, loc, errors)


def lift_or_refuse(vehicle: Vehicle, names: Sequence[str], loc: tuple, errors: Problems) -> Vehicle | None:
    """``models.vehicle.lift_axles`` where the statics hold; else one error at ``loc`` and None."""

    keep = [a for a in vehicle.axles if a.name not in names]
    what = f"lifting {', '.join(names)}"
    if len(keep) < 2:
        errors.append((loc, f"{what} leaves {len(keep)} axle{'s' if len(keep) != 1 else ''} on the road: the statics need two"))
        return None
    if not keep[0].x > 0 > keep[-1].x:
        errors.append((loc, f"{what} leaves the CG outside the axles on the road (x from {keep[0].x:g} to {keep[-1].x:g} m): "
                            "the vehicle would tip"))
        return None
    lifted = lift_axles(vehicle, names)
    bad = [a.name for a in lifted.axles if not a.load > 0]
    if bad:
        errors.append((loc, f"{what} leaves no positive load on {', '.join(bad)}: the statics break"))
        return None
    return lifted


def _two_track_bounds(var: VariableSpec, vehicle: Vehicle | None) -> list[str]:
    """An Ackermann fraction stays in [0, 1], a twin spacing below the axle's track."""
    if vehicle is None or var.axle not in vehicle.axle_names:
        return []
    lo, hi = var.bounds
    if var.name == "ackermann" and (lo < 0 or hi > 1):
        return [f"an Ackermann fraction lies in [0, 1] (got [{lo:g}, {hi:g}])"]
    track = vehicle.axles[vehicle.index(var.axle)].track_width
    if var.name == "twin_spacing" and track is not None and hi >= track:
        return [f"twin spacing up to {hi:g} m is not narrower than the track {track:g} m"]
    return []


def _check_two_track(vehicle: Vehicle, v: VehicleSpec, errors: Problems) -> None:
    """The two-track model's geometry: a track on every axle, twins narrower than their track, an
    Ackermann axle off its reference line; and no two-track keys on the single-track model."""

    def where(i: int, key: str) -> tuple:
        return ("vehicle", "axle_overrides", vehicle.axles[i].name, key) if v.preset is not None else ("vehicle", "axles", i, key)

    two = vehicle.model == "two_track"
    if two and v.kinematics == "small_angle":
        errors.append((("vehicle", "kinematics"), "model two_track has no small-angle form: use kinematics exact"))
    x_ref = reference_x(vehicle) if two else None
    for i, a in enumerate(vehicle.axles):
        if two and a.track_width is None:
            errors.append((where(i, "track_width"), f"axle '{a.name}' needs a track_width for model two_track"))
        if a.twin_spacing is not None:
            if a.tyres != 4:
                errors.append((where(i, "twin_spacing"), f"axle '{a.name}' has {a.tyres} tyres: twin_spacing needs tyres: 4"))
            elif a.track_width is not None and a.twin_spacing >= a.track_width:
                errors.append((where(i, "twin_spacing"), f"axle '{a.name}': twin spacing {a.twin_spacing:g} m is not "
                               f"narrower than its track {a.track_width:g} m"))
        if x_ref is not None and a.ackermann > 0 and a.steer != 0 and abs(a.x - x_ref) < 1e-6:  # x_ref: two_track
            errors.append((where(i, "ackermann"), f"axle '{a.name}' lies on the Ackermann reference line "
                           f"(x = {x_ref:g} m): no Ackermann angle there"))
    given = list(v.axles or []) + list((v.axle_overrides or {}).values())  # the study's own keys (a preset's act on two_track only)
    if not two and (any(a.twin_spacing is not None or a.ackermann is not None for a in given)
                    or v.ackermann_reference_x is not None):
        errors.append((("vehicle", "model"), "ackermann, twin_spacing and ackermann_reference_x act on model two_track only"))


def _check_body(vehicle: Vehicle, errors: Problems) -> None:
    body = vehicle.body
    if body is None:
        return
    spread = vehicle.axles[0].x - vehicle.axles[-1].x
    if body.length < body.front_overhang + spread:
        errors.append((("vehicle", "body", "length"), f"a body of {body.length:g} m is shorter than its front overhang "
                       f"{body.front_overhang:g} m plus the axle spread {spread:.4g} m: the last axle would lie behind it"))


def _x_ordered(x: Sequence[float], loc: tuple, errors: Problems) -> bool:
    """Axles front to rear at distinct positions (two at the same x have no wheelbase between them)."""
    same = [(i, i + 1) for i in range(len(x) - 1) if x[i] == x[i + 1]]
    if same:
        i, j = same[0]
        errors.append((loc, f"axles {i} and {j} are both at x = {x[i]:g} m: each axle needs its own position "
                       "(front to rear, strictly decreasing x)"))
        return False
    if any(x[i] < x[i + 1] for i in range(len(x) - 1)):
        errors.append((loc, f"axles must be listed front to rear with strictly decreasing x (got {list(x)})"))
        return False
    return True


def _check_tyres(vehicle: Vehicle, errors: Problems, preset: bool = False) -> None:
    if vehicle.cg_height > 0:
        for i, a in enumerate(vehicle.axles):
            if a.track_width is None:
                errors.append((("vehicle", "axles", i, "track_width"), f"axle '{a.name}' needs a track_width when cg_height > 0 (load transfer)"))
    if vehicle.load_transfer == "roll" and vehicle.cg_height <= 0:
        errors.append((("vehicle", "load_transfer"), "the roll model needs cg_height > 0"))
    for j, key, msg in roll_problems(vehicle):  # a preset's axle: where its override would be
        where: tuple = () if j is None else ("axle_overrides", vehicle.axles[j].name, key) if preset else ("axles", j, key)
        errors.append((("vehicle",) + where, msg))
    shares = [a.roll_stiffness_share for a in vehicle.axles]
    given = [s for s in shares if s is not None]
    if given and vehicle.roll_setup() is None:
        if len(given) < len(shares):
            errors.append((("vehicle", "axles"), "roll_stiffness_share must be given for every axle or for none"))
        elif abs(sum(given) - 1.0) > 1e-9:
            errors.append((("vehicle", "axles"), f"roll_stiffness_share sums to {sum(given):.6g}, not 1"))


def _check_steady_states(vehicle: Vehicle, maneuver: Maneuver, errors: Problems) -> None:
    """Refuse a study whose baseline has no steady state at a requested point (friction or wheel lift)."""

    setup = vehicle.tyre_setup()
    if setup.closed_form and not setup.has_friction and vehicle.cg_height <= 0:
        return  # the paper's linear model: only the critical speed limits it
    if maneuver.kind == "fixed_path" and maneuver.radius is not None:  # a fixed path has its radius (ManeuverSpec)
        lim = nonlinear.friction_limit(vehicle, maneuver.radius)
        for i, v in enumerate(maneuver.speeds):
            a_y = v * v / maneuver.radius
            if a_y > lim["lateral_acceleration"]:
                errors.append((("maneuver", "speeds_kmh", i), f"{v * 3.6:g} km/h on a {maneuver.radius:g} m circle asks {a_y:.2g} m/s^2; "
                               f"this vehicle holds at most {lim['lateral_acceleration']:.2g} m/s^2 ({lim['reason'].replace('_', ' ')})"))
        if any(e[0][:2] == ("maneuver", "speeds_kmh") for e in errors):
            return
    out = vehicle_outputs(vehicle, maneuver.kind, maneuver.value, maneuver.speeds)
    for i, v in enumerate(maneuver.speeds):
        why = steady_state_problem(out, i)
        if why:
            what = (f"on a {maneuver.radius:g} m circle" if maneuver.kind == "fixed_path" else
                    f"on the route's equivalent station of curvature {maneuver.curvature[i]:.4g} 1/m" if maneuver.curvature
                    else f"with a {math.degrees(cast(float, maneuver.steer)):g} deg step steer")  # a step steer's (ManeuverSpec)
            errors.append((("maneuver", "speeds_kmh", i), f"{v * 3.6:g} km/h {what} has no steady state: {why}"))


def _check_lock(vehicle: Vehicle, maneuver: Maneuver, errors: Problems) -> None:
    """Refuse a circle below the vehicle's turning circle, and a speed whose steady state needs more than a lock."""

    if not has_lock(vehicle):
        return
    if maneuver.kind == "fixed_path" and maneuver.radius is not None:  # a fixed path has its radius (ManeuverSpec)
        tight = tightest_radius(vehicle)
        if tight is not None and maneuver.radius < tight["radius"]:  # a lock: tight is not None
            errors.append((("maneuver", "radius"), f"{maneuver.radius:g} m is below the vehicle's turning circle: at full lock "
                           f"(walking pace) its CG path has a radius of {tight['radius']:.2f} m"))
            return
    steer = vehicle_outputs(vehicle, maneuver.kind, maneuver.value, maneuver.speeds)["steer"].ravel()
    errors += circle_refusals(vehicle, maneuver, steer)


def steady_state_problem(out: dict, j: int) -> str | None:
    """Why column j of numeric steady-state outputs is not a steady state (None if it is one)."""
    if not out["residual"][0, j] <= 1e-9:
        return "the equilibrium has no solution on the linear branch (past the friction limit)"
    if not out["existence_margin"][0, j] > 0:
        return "past the force peak (the solution branch has folded)"
    if not out["lift_margin"][0, j] > 0:
        return "an inner wheel lifts"
    if not out["friction_utilisation"][0, j] <= 1.0:
        return f"a tyre is asked for {out['friction_utilisation'][0, j]:.2f} times its friction limit mu F_N"
    return None


def _check_vehicle(vehicle: Vehicle, errors: Problems) -> None:
    x = [a.x for a in vehicle.axles]
    if any(x[i] <= x[i + 1] for i in range(len(x) - 1)):
        errors.append((("vehicle", "axles"), f"axles must be listed front to rear with strictly decreasing x (got {x})"))
        return
    if not x[0] > 0 > x[-1]:
        errors.append((("vehicle", "axles"), f"the CG (x = 0) must lie between the first and last axle (x from {x[0]} to {x[-1]})"))
    if all(a.steer == 0 for a in vehicle.axles):
        errors.append((("vehicle", "axles"), "no axle is steered (every steer gain is 0)"))
    loads = [a.load for a in vehicle.axles]
    r_vert, r_pitch = equilibrium_residual(vehicle.mass, x, loads)
    if abs(r_vert) > LOAD_TOLERANCE:
        errors.append((("vehicle", "axles"), f"axle loads sum to {sum(loads):.6g} N but M g = {vehicle.mass * 9.81:.6g} N (vertical equilibrium)"))
    if abs(r_pitch) > LOAD_TOLERANCE:
        errors.append((("vehicle", "axles"), f"axle loads put the CG at x = {load_centre(x, loads):+.4f} m, not at 0 (pitch equilibrium)"))


def _route_maneuver(spec: CoreSpec, vehicle: Vehicle | None, errors: Problems,
                    folder: Path) -> tuple[Maneuver, tuple[float, ...]]:
    """Kind route: the Maneuver of the route block's equivalent stations and their weights (None on errors)."""
    from optim.routes import _kind as kind  # lazy: optim.routes._kind costs 2 ms at start-up

    problems = kind.refusals(spec, vehicle)
    stations = None
    if not problems and vehicle is not None:
        stations, problems = kind.resolve(spec, vehicle, folder)
    errors += problems
    if problems or stations is None:  # stations None: no vehicle, or refused
        return Maneuver(spec.maneuver.kind, (), None, None), ()
    m = spec.maneuver
    return Maneuver(m.kind, stations["speeds"], None, None, m.distance, m.abrasion, stations["curvature"],
                    stations["route"]), stations["weights"]


def _maneuver(spec: CoreSpec, vehicle: Vehicle | None, errors: Problems, folder: Path) -> tuple[Maneuver, tuple | None]:
    """The maneuver in SI, and a route's station weights (None for the other kinds)."""
    m = spec.maneuver
    if MANEUVER_KINDS[m.kind].STATIONS:
        return _route_maneuver(spec, vehicle, errors, folder)
    return Maneuver(
        kind=m.kind,
        speeds=tuple(v / 3.6 for v in cast("list[float]", m.speeds_kmh)),  # every kind but route's (ManeuverSpec)
        steer=math.radians(m.steer_deg) if m.steer_deg is not None else None,  # the kinds' STUDY_KEY / STUDY_SCALE
        radius=m.radius,
        distance=m.distance,
        abrasion=m.abrasion,
    ), None


def _check_speeds(vehicle: Vehicle | None, maneuver: Maneuver, errors: Problems) -> None:
    """Every speed below the critical speed, with a steady state, and within the steering lock."""
    vehicle_bad = any(loc[:1] == ("vehicle",) for loc, _ in errors)  # a bad tyre file, say: its stand-in is no vehicle
    if vehicle is None or not maneuver.speeds or vehicle_bad:
        return
    v_crit = critical_speed_value(vehicle.params())
    for i, v in enumerate(maneuver.speeds):
        if v >= v_crit:
            errors.append((("maneuver", "speeds_kmh", i), f"{v * 3.6:g} km/h is at or above the critical speed {v_crit * 3.6:.1f} km/h: no steady state"))
    if not errors:
        _check_steady_states(vehicle, maneuver, errors)
    if not errors and maneuver.curvature is None:
        _check_lock(vehicle, maneuver, errors)


def _objective_axles(spec: CoreSpec, names: list[str], errors: Problems) -> tuple[int, ...]:
    """The objective's axles by index: every axle unless the study names some."""
    obj = spec.objective
    if obj.axles is None:
        return tuple(range(len(names)))
    if not obj.axles:  # unknown names: optim.schema.AxleName
        errors.append((("objective", "axles"), "the list of axles is empty"))
    return tuple(names.index(a) for a in obj.axles if a in names)


def _speed_weights(spec: CoreSpec, maneuver: Maneuver, route_weights: tuple | None, errors: Problems) -> tuple:
    """One weight per speed, at least one positive; a route's: each equivalent station's share of the duty
    cycle's wear per metre."""
    obj = spec.objective
    weights = tuple(obj.speed_weights) if obj.speed_weights is not None else (1.0,) * len(maneuver.speeds)
    if route_weights is not None:
        return route_weights
    if len(weights) != len(maneuver.speeds):
        errors.append((("objective", "speed_weights"), f"{len(weights)} weights for {len(maneuver.speeds)} speeds"))
    elif not any(w > 0 for w in weights):
        errors.append((("objective", "speed_weights"), "at least one weight must be positive"))
    return weights


def _variables(design: DesignSpec, vehicle: Vehicle | None, errors: Problems) -> list[Variable]:
    """The design variables, each under its kind's rules, none twice."""
    variables = []
    for i, var in enumerate(design.variables):
        # the kind's own rules; without a vehicle (refused above) it checks the axle and bounds only
        for where, msg in variable_rules(var.name, var.axle, vehicle, lower=var.bounds[0]):  # type: ignore[arg-type]
            errors.append((("design", "variables", i, where), msg))
        errors += [(("design", "variables", i, "bounds"), msg) for msg in _two_track_bounds(var, vehicle)]
        variables.append(Variable(var.name, var.axle, tuple(var.bounds), var.initial))
    errors += [(("design", "variables", j, "bounds"), msg)  # without a vehicle: none (refused above)
               for j, msg in roll_design_problems(design.variables, vehicle)]  # type: ignore[arg-type]
    labels = [v.label for v in variables]
    for lab in sorted({lab for lab in labels if labels.count(lab) > 1}):
        errors.append((("design", "variables"), f"variable {lab} appears more than once"))
    return variables


def _constraints(design: DesignSpec, vehicle: Vehicle | None, errors: Problems) -> list[Constraint]:
    """The design constraints, each on a metric the vehicle has."""
    constraints = []
    for i, c in enumerate(design.constraints):
        why = metric_vehicle_problem(c.metric, vehicle) if vehicle is not None else None  # no vehicle: refused above
        if why:
            errors.append((("design", "constraints", i, "metric"), why))
        elif needs_geometry(c.metric) and vehicle is not None and geometry_of(vehicle) is None:
            errors.append((("design", "constraints", i, "metric"), f"{c.metric} needs the vehicle's body (vehicle.body) "
                           "and a steering lock (max_steer_deg) on a steered axle"))
        constraints.append(Constraint(c.metric, c.speed_kmh / 3.6 if c.speed_kmh else None, c.min, c.max, c.max_rel_change))
    return constraints


def _check_compare(spec: CoreSpec, errors: Problems) -> None:
    """Each compared kind has its maneuver key, and there is a design to optimise."""
    if spec.compare is None:
        return
    for kind in spec.compare.kinds:
        key = MANEUVER_KINDS[kind].STUDY_KEY
        if getattr(spec.maneuver, key) is None:
            errors.append((("compare", "kinds"), f"comparing {kind} needs maneuver.{key}"))
    if spec.design is None:
        errors.append((("compare",), "compare needs a design block to optimise"))


def _resolve(spec: CoreSpec, vehicle: Vehicle | None, errors: Problems, folder: Path = Path(".")) -> dict:
    maneuver, route_weights = _maneuver(spec, vehicle, errors, folder)
    _check_speeds(vehicle, maneuver, errors)
    axles = _objective_axles(spec, vehicle.axle_names if vehicle else [], errors)
    weights = _speed_weights(spec, maneuver, route_weights, errors)
    variables = _variables(spec.design, vehicle, errors) if spec.design is not None else []
    constraints = _constraints(spec.design, vehicle, errors) if spec.design is not None else []
    if route_weights is None:  # a route brings its own comparison (the duty cycle's)
        _check_compare(spec, errors)
    return dict(
        vehicle=vehicle,
        maneuver=maneuver,
        objective=Objective(spec.objective.measure, axles, weights, *_tyre_data(spec, vehicle, errors)),
        variables=tuple(variables),
        constraints=tuple(constraints),
    )


def tyre_block(spec: CoreSpec) -> TyresSpec:
    """The study's tyre block: ``wear.tyres``, else ``route.tyres``, else the defaults (``optim.core._tread``)."""

    # wear and route: blocks the stages add to the study schema (optim.stages.registry), not CoreSpec's own
    wear, route = getattr(spec, "wear", None), getattr(spec, "route", None)
    if wear is not None:
        return wear.tyres
    if route is not None:
        return route.tyres
    return TyresSpec()


def _tyre_data(spec: CoreSpec, vehicle: Vehicle | None, errors: Problems) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(tyres per axle, tread mass of one tyre per axle [kg]) for the objective; empty without a vehicle."""

    if vehicle is None:
        return (), ()
    t = tyre_block(spec)
    if getattr(spec, "wear", None) is not None:  # the wear stage's block (tyre_block)
        for key in ("count", "tread_depth", "tread_width", "diameter"):
            value = getattr(t, key)
            if isinstance(value, list) and len(value) != vehicle.n_axles:
                errors.append((("wear", "tyres", key), f"{len(value)} values for {vehicle.n_axles} axles"))
    return tuple(float(c) for c in geometry(t, vehicle)["count"]), tuple(float(m) for m in mass_per_tyre(t, vehicle))


def _vehicle_context(data: dict, folder: Path) -> tuple[Vehicle | None, list]:
    """The vehicle block resolved on its own (None if it is invalid), and its semantic problems.

    Validating the rest of the study then knows the axle names (pydantic context
    ``axle_names``), so an unknown axle is reported together with every other schema error.
    """
    try:
        v = VehicleSpec.model_validate(data.get("vehicle"))
    except ValidationError:
        return None, []  # reported with the full validation below
    errors: Problems = []
    kind = (data.get("maneuver") or {}).get("kind") if isinstance(data.get("maneuver"), dict) else None
    return _resolve_vehicle(v, errors, folder, kind), errors


def _source(source: str | Path | dict) -> tuple[dict, dict, str, dict]:
    """(data, line index, name used in messages, source record) of a path or a dict."""
    if isinstance(source, dict):
        text = json.dumps(source, sort_keys=True, default=str).encode()
        return source, {}, DICT_SOURCE, {"path": None, "sha256": hashlib.sha256(text).hexdigest()}
    if not isinstance(source, (str, Path)):
        raise StudyError(f"a study is a file path or a dict, not {type(source).__name__}")
    path = Path(source)
    data, lines = load_yaml(path)
    return data, lines, str(path), {"path": path.as_posix(), "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}


def messages(where: str, lines: dict, errors: Problems) -> list[str]:
    """One-line messages ``where:line: dotted.path: what`` of (location, message) pairs."""
    out = []
    for loc, msg in errors:
        line = _line_of(lines, loc)
        out.append(f"{where}:{line}: {key_path(loc)}: {msg}" if line else f"{where}: {key_path(loc)}: {msg}")
    return out


def load_core(source: str | Path | dict, schema: type[CoreSpec]) -> tuple[Study | None, list[str], tuple]:
    """Validate a study file or dict: (core Study or None, every problem as a message, (where, lines)).

    ``schema``: the study file's schema, the core's and the stages' blocks (``optim.stages.registry``,
    ``STAGES.study_schema()``).

    Schema problems of every block (stage blocks included) are all reported; the core's
    semantic checks (vehicle statics, speeds, objective, design) run when the schema holds.
    """
    data, lines, where, record = _source(source)
    folder = Path(record["path"]).parent if record["path"] else Path(".")  # tyre files named in the study
    vehicle, errors = _vehicle_context(data, folder)
    context = {"axle_names": vehicle.axle_names} if vehicle is not None else {}
    try:
        spec = schema.model_validate(data, context=context)
    except ValidationError as exc:
        return None, _pydantic_messages(exc, where, lines, schema) + messages(where, lines, errors), (where, lines)
    resolved = _resolve(spec, vehicle, errors, folder)

    errors += limits.check(spec)  # counts together against the memory available now
    if errors:
        return None, messages(where, lines, errors), (where, lines)
    study = Study(
        name=spec.study,
        description=spec.description,
        solver=spec.solver,
        compare=spec.compare,
        source=record,
        spec=spec.model_dump(mode="json", exclude_none=True),
        config=spec,
        **resolved,
    )
    return study, [], (where, lines)
