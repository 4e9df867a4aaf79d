"""The study file's schema (pydantic, strict, unknown keys are errors).

Units in keys say so: ``speeds_kmh``, ``steer_deg``; everything else is SI.
Validation into typed objects happens once, in ``optim.study``.
"""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class AxleSpec(Strict):
    name: str
    x: float
    cornering_stiffness: Positive
    steer: float = 0.0
    load: Positive | None = None


class AxleOverride(Strict):
    x: float | None = None
    cornering_stiffness: Positive | None = None
    steer: float | None = None
    load: Positive | None = None


class VehicleSpec(Strict):
    preset: str | None = None
    mass: Positive | None = None
    yaw_inertia: Positive | None = None
    reference_load: Positive | None = None
    axles: list[AxleSpec] | None = None
    axle_overrides: dict[str, AxleOverride] | None = None

    @model_validator(mode="after")
    def _complete(self):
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
    kind: Literal["step_steer", "fixed_path"]
    speeds_kmh: Annotated[list[Positive], Field(min_length=1)]
    steer_deg: float | None = None
    radius: Positive | None = None
    distance: Positive = 1.0
    abrasion: Positive = 1.0

    @model_validator(mode="after")
    def _parameter(self):
        if self.kind == "step_steer" and self.steer_deg is None:
            raise ValueError("kind step_steer needs steer_deg")
        if self.kind == "fixed_path" and self.radius is None:
            raise ValueError("kind fixed_path needs radius")
        if self.steer_deg is not None and self.steer_deg == 0:
            raise ValueError("steer_deg must not be 0 (no cornering, no lateral wear)")
        return self


class VariableSpec(Strict):
    name: Literal["steer", "Ld", "Lt", "cornering_stiffness", "cornering_stiffness_scale", "wheelbase_scale"]
    axle: str | None = None
    bounds: Annotated[list[float], Field(min_length=2, max_length=2)]
    initial: float | None = None

    @model_validator(mode="after")
    def _bounds(self):
        lo, hi = self.bounds
        if not lo < hi:
            raise ValueError(f"bounds [{lo}, {hi}] are inverted or empty (need lower < upper)")
        if self.initial is not None and not lo <= self.initial <= hi:
            raise ValueError(f"initial {self.initial} lies outside bounds [{lo}, {hi}]")
        return self


class ConstraintSpec(Strict):
    metric: Literal["understeer_gradient", "equivalent_wheelbase", "yaw_rate_gain"]
    speed_kmh: Positive | None = None
    min: float | None = None
    max: float | None = None
    max_rel_change: Positive | None = None

    @model_validator(mode="after")
    def _limits(self):
        if self.min is None and self.max is None and self.max_rel_change is None:
            raise ValueError("a constraint needs min, max or max_rel_change")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"min {self.min} exceeds max {self.max}")
        if self.metric == "yaw_rate_gain" and self.speed_kmh is None:
            raise ValueError("yaw_rate_gain needs speed_kmh")
        return self


class DesignSpec(Strict):
    variables: Annotated[list[VariableSpec], Field(min_length=1)]
    constraints: list[ConstraintSpec] = []


class ObjectiveSpec(Strict):
    measure: Literal["total", "max_axle"] = "total"
    axles: list[str] | None = None
    speed_weights: list[NonNegative] | None = None


class SolverSpec(Strict):
    max_iter: Annotated[int, Field(gt=0)] = 500
    tol: Positive = 1e-10


class CompareSpec(Strict):
    """Optimise the same design under each maneuver kind x objective measure."""

    kinds: list[Literal["step_steer", "fixed_path"]] = ["step_steer", "fixed_path"]
    measures: list[Literal["total", "max_axle"]] = ["total", "max_axle"]


class SweepSpec(Strict):
    """Batch sweep over the design variables' bounds, crossed with the speeds (and ``radii``)."""

    method: Literal["grid", "lhs", "sobol"] = "lhs"
    points: Annotated[int, Field(gt=0)] | None = None  # designs (grid: levels = round(points^(1/n)))
    levels: Annotated[int, Field(ge=2)] | list[Annotated[int, Field(ge=2)]] | None = None  # grid only
    seed: int = 0
    chunk_size: Annotated[int, Field(gt=0)] = 20000  # designs per Parquet chunk
    radii: Annotated[list[Positive], Field(min_length=1)] | None = None  # m, fixed_path only
    backend: Literal["auto", "c", "casadi"] = "auto"  # compiled C (casadi codegen) or casadi's map
    best: Annotated[int, Field(gt=0)] = 10  # rows of the report's table of best designs

    @model_validator(mode="after")
    def _size(self):
        if self.method == "grid":
            if self.points is None and self.levels is None:
                raise ValueError("method grid needs points or levels")
        else:
            if self.points is None:
                raise ValueError(f"method {self.method} needs points")
            if self.levels is not None:
                raise ValueError(f"levels is for method grid, not {self.method}")
        return self


class StudySpec(Strict):
    study: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$")]
    description: str = ""
    vehicle: VehicleSpec
    maneuver: ManeuverSpec
    design: DesignSpec | None = None
    objective: ObjectiveSpec = ObjectiveSpec()
    solver: SolverSpec = SolverSpec()
    compare: CompareSpec | None = None
    sweep: SweepSpec | None = None
