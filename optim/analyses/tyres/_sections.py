"""The typed section of the tyres stage: results.json ``tyres`` (SI)."""
from __future__ import annotations

from dataclasses import dataclass

from optim.results import Section


@dataclass(frozen=True)
class TyreAxle(Section):
    """An axle's tyres: how many, and the tyre (its ``describe()``: the model and its file's numbers)."""

    name: str
    tyres: float
    tyre: dict  # the tyre model's own description: its keys depend on the model


@dataclass(frozen=True)
class Reoptimised(Section):
    """The design re-optimised under one tyre model from the study's start; a failure has its status only."""

    status: str
    success: bool
    design: dict[str, float] | None = None  # variable label -> value (SI)
    objective: float | None = None  # [N m]
    objective_baseline: float | None = None
    objective_change_percent: float | None = None
    OPTIONAL = ("design", "objective", "objective_baseline", "objective_change_percent")


@dataclass(frozen=True)
class PointTable(Section):
    """One tyre model's steady states per speed (per speed and axle for the lists of lists), SI."""

    steady_state: list[bool]
    lateral_acceleration: list[float]
    friction_limit_lateral_acceleration: list[float | None]  # the largest a_y with a steady state on the same circle
    friction_utilisation: list[float]
    total_wear: list[float]  # [N m per m]
    wear: list[list[float]]  # [speed][axle]
    slip_angles: list[list[float]]
    lateral_forces: list[list[float]]
    tyre_loads_outer: list[list[float]]
    tyre_loads_inner: list[list[float]]


@dataclass(frozen=True)
class PointComparison(Section):
    """Both tyre models at one design, and where the linear model's total wear is off by more than the flag."""

    linear: PointTable
    magic_formula: PointTable
    linear_model_wear_difference: list[float | None]  # linear / saturating - 1; None without a saturating steady state
    flagged: list[bool]


@dataclass(frozen=True)
class SettledClaim(Section):
    """A step response's worst-axle claim on the settled (steady-state) wear under one tyre model."""

    check: str
    holds: bool
    value: str
    worst_axle: list[str]  # per speed
    lateral_acceleration: list[float]
    wear: list[list[float]]  # [speed][axle]
    steady_state_reason: list[str | None]  # None where there is a steady state


@dataclass(frozen=True)
class LinearBound(Section):
    """The linear model's convex bound; in a linear study the bound stage's section has it (``in_section``)."""

    objective: dict[str, float]  # design (baseline, optimum) -> its objective under the linear model
    steerable: list[str]
    bound: float | None
    in_section: str | None = None
    status: str | None = None
    OPTIONAL = ("in_section", "status")


@dataclass(frozen=True)
class BoundBasis(Section):
    """Where both bounds rest on another kinematics than the study's objectives."""

    kinematics: str
    study_kinematics: str
    applies: bool


@dataclass(frozen=True)
class TyreBounds(Section):
    """The convex bound of each tyre model against that model's own wear."""

    measure: str
    vehicle: str  # the design whose bound it is: optimum or baseline
    linear: LinearBound
    magic_formula: dict  # optim.analyses.bound._saturating.SaturatingBound's fields, its ``bound`` and each design's ``objective``
    basis: BoundBasis | None = None
    OPTIONAL = ("basis",)


@dataclass(frozen=True)
class TyresSection(Section):
    """results.json ``tyres``: the linear model against the saturating tyre of the same files (SI)."""

    speeds: list  # m/s
    flag_threshold: float  # the linear model's wear error flagged above this (relative)
    baseline: PointComparison
    axles: list[TyreAxle]
    settled_claim: dict[str, SettledClaim] | None = None  # tyre model -> the step response's claim under it
    transient_speeds: list | None = None  # m/s
    optimum: PointComparison | None = None  # as baseline, at the optimum's design
    optimum_by_model: dict[str, Reoptimised] | None = None  # tyre model -> the design re-optimised under it
    bounds: TyreBounds | None = None
    OPTIONAL = ("settled_claim", "transient_speeds", "optimum", "optimum_by_model", "bounds")
