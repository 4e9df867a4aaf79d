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
class TyresSection(Section):
    """results.json ``tyres``: the linear model against the saturating tyre of the same files (SI)."""

    speeds: list  # m/s
    flag_threshold: float  # the linear model's wear error flagged above this (relative)
    baseline: dict  # per model per speed: a_y, friction limit and use, wear, slips, forces, tyre loads; the difference
    axles: list[TyreAxle]
    settled_claim: dict | None = None  # a step response's worst-axle claim on the settled wear, per model
    transient_speeds: list | None = None  # m/s
    optimum: dict | None = None  # as baseline, at the optimum's design
    optimum_by_model: dict[str, Reoptimised] | None = None  # tyre model -> the design re-optimised under it
    bounds: dict | None = None  # the convex bound of each model against that model's wear
    OPTIONAL = ("settled_claim", "transient_speeds", "optimum", "optimum_by_model", "bounds")
