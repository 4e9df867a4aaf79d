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


class SobolSpec(Strict):
    """Global sensitivity (SALib): ``samples`` N (power of 2; N (D + 2) model runs), uniform
    bounds of +/- ``bounds_percent`` of each parameter, or explicit ``bounds`` by label (SI)."""

    samples: Annotated[int, Field(gt=0)] = 1024
    seed: int = 1
    bounds_percent: Positive = 20.0
    bounds: dict[str, Annotated[list[float], Field(min_length=2, max_length=2)]] = {}
    num_resamples: Annotated[int, Field(gt=0)] = 100
    conf_level: Annotated[float, Field(gt=0, lt=1)] = 0.95


class SensitivitySpec(Strict):
    """Sensitivity of the objective and each axle's wear to the vehicle parameters (``optim.sensitivity``)."""

    local: bool = True
    one_at_a_time: list[float] | None = [-20.0, -10.0, 10.0, 20.0]  # per cent moves
    sobol: SobolSpec | None = None
    steer: Literal["nonzero", "all"] = "nonzero"  # which axles' steer gains are parameters
    maneuver: bool = False  # also radius (or steer input), abrasion and distance
    parameters: list[str] | None = None  # subset of parameter labels (default: all)
class BoundSpec(Strict):
    """Convex lower bound (fixed_path only): axles that may steer independently (default: the steered ones)."""

    steerable: Annotated[list[str], Field(min_length=1)] | None = None


class ParetoSpec(Strict):
    """Multi-objective search: wear against the relative change of a handling metric from the baseline."""

    handling: Literal["understeer_gradient_change", "yaw_rate_gain_change"]
    speed_kmh: Positive | None = None
    trials: Annotated[int, Field(gt=0)] = 300
    sampler: Literal["nsga2", "motpe"] = "nsga2"
    seed: int = 1  # the CLI's --seed, where given, takes precedence

    @model_validator(mode="after")
    def _speed(self):
        if self.handling == "yaw_rate_gain_change" and self.speed_kmh is None:
            raise ValueError("yaw_rate_gain_change needs speed_kmh")
        if self.handling != "yaw_rate_gain_change" and self.speed_kmh is not None:
            raise ValueError(f"speed_kmh is only for yaw_rate_gain_change (handling is {self.handling})")
        return self


class SearchSpec(Strict):
    """Global search around the IPOPT optimum (``optim.stages.search``)."""

    trials: Annotated[int, Field(gt=0)] = 200  # COMPLETE optuna trials to reach
    timeout: Positive | None = None  # s, per run (a resumed run gets its own)
    sampler: Literal["tpe", "cmaes", "random", "grid"] = "tpe"
    multistart: Annotated[int, Field(ge=0)] = 8  # IPOPT starts spread over the bounds
    spread: Literal["sobol", "lhs"] = "sobol"  # how the multistart starts are spread (scipy.stats.qmc)
    polish: Annotated[int, Field(ge=0)] = 3  # best optuna trials polished by IPOPT
    grid_points: Annotated[int, Field(ge=3)] | None = None  # per variable, 1-2 variable studies


class StudySpec(Strict):
    study: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$")]
    description: str = ""
    vehicle: VehicleSpec
    maneuver: ManeuverSpec
    design: DesignSpec | None = None
    objective: ObjectiveSpec = ObjectiveSpec()
    solver: SolverSpec = SolverSpec()
    compare: CompareSpec | None = None
    sensitivity: SensitivitySpec | None = None
    bound: BoundSpec | None = None
    pareto: ParetoSpec | None = None
    search: SearchSpec | None = None
