"""The study file's schema (pydantic, strict, unknown keys are errors).

Units in keys say so: ``speeds_kmh``, ``steer_deg``; everything else is SI.
Validation into typed objects happens once, in ``optim.study``.

Every number is finite, not subnormal, and within the physical range of ``RANGES`` (documented in
docs/study-file.md, "Limits of a study file"); every count has a maximum (``MAX``) so no input can ask
for unbounded time or memory; names are safe slugs.

This module holds the core's blocks (``CoreSpec``) and the field types every block is built from
(``Strict``, ``Real``, ``Count``, ``short_list``, ...). Each stage's block lives in its feature's home and
is joined to the study schema by the stage registry (``optim.stages.registry``); ``BLOCK_HOMES`` says
where, and ``optim.schema.SearchSpec`` and the like still resolve there.
"""
from __future__ import annotations

import importlib
import math
import re
import sys
from collections.abc import Callable
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationInfo, model_validator

from models.maneuvers import KINDS as MANEUVER_KINDS
from models.maneuvers import SPEED_KINDS
from models.tyres import MODELS as TYRE_MODELS
from optim.metrics import METRICS
from optim.metrics import check as metric_rules
from optim.objectives import MEASURES
from optim.reporting._mdtext import CONTROL
from optim.variables import KINDS as VARIABLE_KINDS

ManeuverKind = Literal[tuple(MANEUVER_KINDS)]  # the registries name what a study may ask for
SpeedKind = Literal[SPEED_KINDS]  # kinds that drive the study's speeds_kmh (a route brings its own stations)
MetricName = Literal[tuple(METRICS)]
TyreModelName = Literal[tuple(TYRE_MODELS)]
MeasureName = Literal[tuple(MEASURES)]

# quantity -> (lowest, highest, unit): what a study may ask for (a guard against typos and overflow, not a model limit)
RANGES = {
    "mass": (1.0, 1e6, "kg"),
    "yaw_inertia": (0.1, 1e8, "kg m^2"),
    "load": (1.0, 1e7, "N"),  # axle loads and reference_load
    "x": (-100.0, 100.0, "m"),  # axle positions from the CG
    "cornering_stiffness": (100.0, 1e8, "N/rad"),
    "steer": (-10.0, 10.0, "-"),  # axle steer gains
    "speed_kmh": (0.1, 500.0, "km/h"),
    "steer_deg": (-45.0, 45.0, "deg"),
    "steer_input": (-0.8, 0.8, "rad"),
    "radius": (1.0, 1e5, "m"),
    "distance": (1e-6, 1e9, "m"),
    "abrasion": (1e-12, 1e12, "-"),
    "weight": (0.0, 1e6, "-"),  # objective.speed_weights
    "tol": (1e-14, 1e-2, "-"),
    "Ld": (0.01, 50.0, "m"),
    "Lt": (0.01, 50.0, "m"),
    "cornering_stiffness_scale": (1e-3, 100.0, "-"),
    "wheelbase_scale": (1e-3, 100.0, "-"),
    "cg_shift": (-50.0, 50.0, "m"),
    "tandem_shift": (-50.0, 50.0, "m"),
    "scale": (1e-3, 100.0, "-"),  # variants' modify.scale
    "percent": (-1e4, 1e4, "%"),
    "duration": (1e-3, 3600.0, "s"),
    "timeout": (1e-3, 7 * 86400.0, "s"),
    "limit": (-1e9, 1e9, "-"),  # constraint min / max (handling metrics, SI)
    "rel_change": (1e-9, 1e3, "-"),
    "track_width": (0.0, 10.0, "m"),  # open below: a track width must be positive
    "cg_height": (0.0, 20.0, "m"),
    "mu": (0.0, 5.0, "-"),  # open below
    "share": (0.0, 1.0, "-"),  # roll_stiffness_share
    "ackermann": (0.0, 1.0, "-"),  # the design variable: an Ackermann fraction
    "roll_stiffness_front_share": (0.0, 1.0, "-"),  # the design variable: strictly inside (optim.variables)
    "twin_spacing": (0.0, 10.0, "m"),
    "max_steer_deg": (0.0, 89.0, "deg"),  # open below: a lock of 0 steers nothing
    "body_length": (0.0, 100.0, "m"),  # open below
    "body_width": (0.0, 10.0, "m"),  # open below
    "front_overhang": (0.0, 50.0, "m"),
    "roll_stiffness": (0.0, 1e9, "N m/rad"),  # open below: > 0 (a rigid body is load_transfer: rigid)
    "height": (0.0, 20.0, "m"),  # roll_centre_height, unsprung_cg_height
    "unsprung_mass": (0.0, 1e5, "kg"),
}
# count-type settings: the most a study may ask for (memory and time are then checked by optim.inputs._limits)
MAX = {
    "axles": 20, "speeds": 100, "list": 100, "max_iter": 100_000, "trials": 100_000, "multistart": 1_000,
    "polish": 100, "grid_points": 100_001, "sweep_points": 1_000_000_000, "levels": 100_000, "chunk_size": 1_000_000,
    "best": 1_000, "sobol_samples": 2**20, "num_resamples": 10_000, "parameters": 1_000, "seed": 2**32 - 1,
    "variants": 100, "name": 100, "text": 10_000,
}


def _range_check(quantity: str, lo_open: bool = False) -> Callable[[float], float]:
    lo, hi, unit = RANGES[quantity]

    def check(x: float) -> float:
        x = float(x)
        if x != 0 and abs(x) < sys.float_info.min:
            raise ValueError(f"{x!r} is a subnormal number (below {sys.float_info.min:.3g}): too small to compute with")
        if not (lo < x if lo_open else lo <= x) or not x <= hi:
            raise ValueError(f"{x:g} {unit} lies outside the physical range {'(' if lo_open else '['}{lo:g}, {hi:g}] {unit}"
                             f" of {quantity}")
        return x
    return check


def Real(quantity: str, lo_open: bool = False) -> Any:  # noqa: ANN401 - an Annotated type, a field's annotation
    """A finite, normal float within ``RANGES[quantity]``."""
    return Annotated[float, AfterValidator(_range_check(quantity, lo_open))]


def in_range(quantity: str, x: float) -> str | None:
    """The problem with ``x`` as a ``quantity`` (None when it is fine): for checks outside a field type."""
    if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x):
        return f"{x!r} is not a finite number"
    try:
        _range_check(quantity)(x)
    except ValueError as exc:
        return str(exc)
    return None


def Count(hi_key: str, lo: int = 1) -> Any:  # noqa: ANN401 - an Annotated type
    return Annotated[int, Field(ge=lo, le=MAX[hi_key])]


def _slug(x: str) -> str:

    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_-]{0,99}", x):
        shown = x if len(x) <= 40 else x[:40] + "..."
        raise ValueError(f"{shown!r} is not a safe name: use 1 to {MAX['name']} letters, digits, '_' and '-', "
                         "starting with a letter or digit (no '.', '/', spaces)")
    return x


def _line(x: str) -> str:
    if not x.strip() or any(c in x for c in "\n\r\t") or CONTROL.search(x) or len(x) > MAX["name"]:
        shown = x if len(x) <= 40 else x[:40] + "..."
        raise ValueError(f"{shown!r}: a name must be one non-empty line of at most {MAX['name']} characters")
    return x


Slug = Annotated[str, AfterValidator(_slug)]  # used as a file or folder name
Name = Annotated[str, AfterValidator(_line)]  # shown in reports and tables
def _text(x: str) -> str:
    bad = CONTROL.search(x.replace("\r", ""))
    if bad:
        raise ValueError(f"holds the control character U+{ord(bad.group()):04X} at position {bad.start()}: "
                         "text may hold tabs and line breaks, no other control characters")
    return x


Text = Annotated[str, Field(max_length=MAX["text"]), AfterValidator(_text)]
Seed = Annotated[int, Field(ge=0, le=MAX["seed"])]
SpeedKmh = Real("speed_kmh")  # named: mypy reads a call inside list[...] as no type at all
Speeds = Annotated[list[SpeedKmh], Field(min_length=1, max_length=MAX["speeds"])]


def short_list(item: Any, min_length: int = 0, key: str = "list") -> Any:  # noqa: ANN401 - an Annotated type
    return Annotated[list[item], Field(min_length=min_length, max_length=MAX[key])]


def _known_axle(name: str, info: ValidationInfo) -> str:
    names = (info.context or {}).get("axle_names")  # given by optim.study once the vehicle block is valid
    if names is not None and name not in names:
        raise ValueError(f"no axle '{name}' (axles: {', '.join(names)})")
    return name


AxleName = Annotated[Slug, AfterValidator(_known_axle)]  # an axle of the study's vehicle


class Strict(BaseModel):
    # defer_build: each model's validator is built when it first validates, not at import: a process that imports
    # the engine or unpickles a validated study (a spawned worker) builds none (0.09 s of import optim.run's CPU)
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, defer_build=True)


def _tyre_count(n: int) -> int:
    if n < 2 or n % 2:
        raise ValueError(f"tyres must be an even number of at least 2 (2 single, 4 twin; got {n})")
    return n


TyreCount = Annotated[int, Field(le=16), AfterValidator(_tyre_count)]


class TyreSpec(Strict):
    """A tyre property file (.tir, PAC2002), relative to the study file or a shipped one
    (``models/tyres/data/NAME.tir``). ``model: linear`` linearises it at the static load."""

    file: Annotated[str, Field(min_length=1, max_length=1000)]
    model: TyreModelName = "magic_formula"


class AxleSpec(Strict):
    name: Slug
    x: Real("x")
    cornering_stiffness: Real("cornering_stiffness") | None = None
    steer: Real("steer") = 0.0
    load: Real("load") | None = None
    tyres: TyreCount = 2
    track_width: Real("track_width", lo_open=True) | None = None
    tyre: TyreSpec | None = None
    mu: Real("mu", lo_open=True) | None = None
    roll_stiffness_share: Real("share") | None = None
    ackermann: Real("share") | None = None  # 0 parallel wheels .. 1 full Ackermann (two_track)
    twin_spacing: Real("track_width", lo_open=True) | None = None  # m between a twin's tyre centres (two_track)
    max_steer_deg: Real("max_steer_deg", lo_open=True) | None = None  # lock of the inner road wheel
    roll_stiffness: Real("roll_stiffness", lo_open=True) | None = None
    roll_centre_height: Real("height") | None = None
    unsprung_mass: Real("unsprung_mass") | None = None
    unsprung_cg_height: Real("height", lo_open=True) | None = None
    effective_track: Real("track_width", lo_open=True) | None = None
    lifted: bool = False  # off the road: no load, no force, no wear (models.vehicle.lift_axles)

    @model_validator(mode="after")
    def _stiffness_or_file(self) -> AxleSpec:
        if self.tyre is not None and self.cornering_stiffness is not None:
            raise ValueError("give either cornering_stiffness or tyre.file, not both (the file gives the stiffness)")
        if self.tyre is None and self.cornering_stiffness is None:
            raise ValueError("an axle needs cornering_stiffness or tyre: {file: PATH.tir}")
        if self.tyre is not None and self.mu is not None:
            raise ValueError("mu comes from the tyre file (PDY1): do not give both")
        return self


class AxleOverride(Strict):
    x: Real("x") | None = None
    cornering_stiffness: Real("cornering_stiffness") | None = None
    steer: Real("steer") | None = None
    load: Real("load") | None = None
    tyres: TyreCount | None = None
    track_width: Real("track_width", lo_open=True) | None = None
    tyre: TyreSpec | None = None
    mu: Real("mu", lo_open=True) | None = None
    roll_stiffness_share: Real("share") | None = None
    ackermann: Real("share") | None = None
    twin_spacing: Real("track_width", lo_open=True) | None = None
    max_steer_deg: Real("max_steer_deg", lo_open=True) | None = None
    roll_stiffness: Real("roll_stiffness", lo_open=True) | None = None
    roll_centre_height: Real("height") | None = None
    unsprung_mass: Real("unsprung_mass") | None = None
    unsprung_cg_height: Real("height", lo_open=True) | None = None
    effective_track: Real("track_width", lo_open=True) | None = None
    lifted: bool | None = None  # off the road (models.vehicle.lift_axles)

    @model_validator(mode="after")
    def _stiffness_or_file(self) -> AxleOverride:
        if self.tyre is not None and self.cornering_stiffness is not None:
            raise ValueError("give either cornering_stiffness or tyre.file, not both (the file gives the stiffness)")
        return self


class BodySpec(Strict):
    """The body's plan rectangle [m]; ``front_overhang`` ahead of the first axle."""

    length: Real("body_length", lo_open=True)
    width: Real("body_width", lo_open=True)
    front_overhang: Real("front_overhang")


class VehicleSpec(Strict):
    preset: Slug | None = None
    mass: Real("mass") | None = None
    yaw_inertia: Real("yaw_inertia") | None = None
    reference_load: Real("load") | None = None
    axles: short_list(AxleSpec, key="axles") | None = None
    axle_overrides: Annotated[dict[Slug, AxleOverride], Field(max_length=MAX["axles"])] | None = None
    cg_height: Real("cg_height") | None = None  # m; 0 (the default without a preset) = no load transfer
    # rigid: the rigid body's load transfer; roll: the static roll model (models.roll); None: roll when
    # every axle gives roll_stiffness (the real-vehicle presets do), else rigid
    load_transfer: Literal["rigid", "roll"] | None = None
    # every axle on this tyre model: linear (each file linearised at its static load, mu = PDY1) or
    # magic_formula (every axle needs a tyre file); None = as each axle says
    tyre_model: TyreModelName | None = None
    # exact (atan2 slip angles, forces resolved through the wheel angles) or small_angle (the seed's
    # linearised trigonometry); None = exact for a real-vehicle preset, small_angle otherwise
    # (optim.study.default_kinematics, docs/kinematics.md)
    kinematics: Literal["exact", "small_angle"] | None = None
    # two_track: each axle's two sides (and a twin's two tyres) as wheel stations of their own (exact kinematics)
    model: Literal["single_track", "two_track"] | None = None
    ackermann_reference_x: Real("x") | None = None  # m; None = the mean x of the unsteered axles
    body: BodySpec | None = None  # the turning circle and swept path (models.turning)

    @model_validator(mode="after")
    def _complete(self) -> VehicleSpec:
        if self.preset is None:
            missing = [k for k in ("mass", "yaw_inertia", "axles") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"without a preset the vehicle needs {', '.join(missing)}")
            if self.axle_overrides:
                raise ValueError("axle_overrides needs a preset (edit axles directly)")
        elif self.axles is not None:
            raise ValueError("give either preset (with axle_overrides) or axles, not both")
        return self


class ManeuverSpec(Strict):
    kind: ManeuverKind
    speeds_kmh: Speeds | None = None  # every kind but route (whose stations bring their speeds)
    steer_deg: Real("steer_deg") | None = None
    radius: Real("radius") | None = None
    distance: Real("distance") = 1.0
    abrasion: Real("abrasion") = 1.0

    @model_validator(mode="after")
    def _parameter(self) -> ManeuverSpec:
        kind = MANEUVER_KINDS[self.kind]
        if kind.STATIONS:  # the study's route block gives speeds and curvature (optim.study)
            given = [k for k in ("speeds_kmh", "steer_deg", "radius") if getattr(self, k) is not None]
            if given:
                raise ValueError(f"kind {self.kind} takes its speeds and curvature from the route block's stations: "
                                 f"remove {', '.join(given)}")
            return self
        if self.speeds_kmh is None:
            raise ValueError(f"kind {self.kind} needs speeds_kmh")
        key = kind.STUDY_KEY  # the kind's own parameter
        if getattr(self, key) is None:
            raise ValueError(f"kind {self.kind} needs {key}")
        if self.steer_deg is not None and self.steer_deg == 0:
            raise ValueError("steer_deg must not be 0 (no cornering, no lateral wear)")
        return self


VariableName = Literal[tuple(VARIABLE_KINDS)]


class VariableSpec(Strict):
    name: VariableName
    axle: AxleName | None = None
    bounds: Annotated[list[Real("limit")], Field(min_length=2, max_length=2)]
    initial: Real("limit") | None = None

    @model_validator(mode="after")
    def _bounds(self) -> VariableSpec:
        lo, hi = self.bounds
        for x in (lo, hi) + ((self.initial,) if self.initial is not None else ()):
            problem = in_range(self.name, x)
            if problem:
                raise ValueError(problem)
        if not lo < hi:
            raise ValueError(f"bounds [{lo}, {hi}] are inverted or empty (need lower < upper)")
        if self.initial is not None and not lo <= self.initial <= hi:
            raise ValueError(f"initial {self.initial} lies outside bounds [{lo}, {hi}]")
        return self


class ConstraintSpec(Strict):
    metric: MetricName
    speed_kmh: Real("speed_kmh") | None = None
    min: Real("limit") | None = None
    max: Real("limit") | None = None
    max_rel_change: Real("rel_change") | None = None

    @model_validator(mode="after")
    def _limits(self) -> ConstraintSpec:
        if self.min is None and self.max is None and self.max_rel_change is None:
            raise ValueError("a constraint needs min, max or max_rel_change")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"min {self.min} exceeds max {self.max}")
        problem = metric_rules(self.metric, self.speed_kmh)  # the metric's own rule
        if problem:
            raise ValueError(problem)
        return self


class DesignSpec(Strict):
    variables: short_list(VariableSpec, 1)
    constraints: short_list(ConstraintSpec) = []


class ObjectiveSpec(Strict):
    measure: MeasureName = "total"  # optim.objectives
    axles: short_list(AxleName, key="axles") | None = None
    speed_weights: short_list(Real("weight"), key="speeds") | None = None


class SolverSpec(Strict):
    max_iter: Count("max_iter") = 500
    tol: Real("tol") = 1e-10
    timeout_s: Real("timeout") = 3600.0  # wall time of each IPOPT solve (reached: status Maximum_WallTime_Exceeded)


class CompareSpec(Strict):
    """Optimise the same design under each maneuver kind x objective measure."""

    kinds: short_list(SpeedKind) = list(SPEED_KINDS)
    measures: short_list(MeasureName) = ["total", "max_axle"]


class CoreSpec(Strict):
    """The study file's core; each stage adds its optional block (``optim.stages.registry``: ``STAGES.study_schema()``)."""

    study: Slug
    description: Text = ""
    workers_beyond_cores: bool = False  # --workers may exceed the machine's cores (else capped at them, with a note)
    vehicle: VehicleSpec
    maneuver: ManeuverSpec
    design: DesignSpec | None = None
    objective: ObjectiveSpec = ObjectiveSpec()
    solver: SolverSpec = SolverSpec()
    compare: CompareSpec | None = None


# each stage's block, in its feature's home (they import the field types above, so this module imports none
# of them): the names resolve on first use, as ``optim.schema.SearchSpec``
BLOCK_HOMES = {
    "SobolSpec": "optim.analyses.sensitivity._spec", "SensitivitySpec": "optim.analyses.sensitivity._spec",
    "ModificationSpec": "optim.analyses.variants._spec", "ExpectSpec": "optim.analyses.variants._spec",
    "VariantSpec": "optim.analyses.variants._spec", "VariantSweepSpec": "optim.analyses.variants._spec",
    "VariantsSpec": "optim.analyses.variants._spec", "BoundSpec": "optim.analyses.bound._spec", "ParetoSpec": "optim.analyses.pareto._spec",
    "TransientSpec": "optim.analyses.transient._spec", "SweepSpec": "optim.sweep._spec", "SearchSpec": "optim.search._spec",
    "WearSpec": "optim.analyses.wear._spec", "TyresSpec": "optim.routes._spec", "AbrasionSpec": "optim.routes._spec",
}


def __getattr__(name: str) -> type[BaseModel]:
    """A stage's block by its former name here (``BLOCK_HOMES``)."""
    if name not in BLOCK_HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(BLOCK_HOMES[name]), name)
