"""The Pareto stage's typed results, named as in results.json's ``pareto`` section."""
from __future__ import annotations

from dataclasses import dataclass

from optim.results import Section
from optim.runtime._deadline import Stopped


@dataclass(frozen=True)
class ParetoPoint(Section):
    """A design's two objectives: wear [N m] and the handling change from the baseline [%] (its size and signed)."""

    wear: float
    handling_change_percent: float
    handling_change_signed_percent: float


@dataclass(frozen=True)
class FrontDesign(Section):
    """A design on the Pareto front (feasible only), with each axle's speed-weighted wear [N m]."""

    number: int
    design: dict[str, float]  # label -> value (SI): a map, its keys the study's design variables
    wear: float
    handling_change_percent: float
    handling_change_signed_percent: float
    axle_wear: list[float]


@dataclass(frozen=True)
class ParetoTrial(Section):
    """One optuna trial: its objectives and feasibility when it finished, else why it failed."""

    number: int
    state: str
    design: dict[str, float]  # label -> value (SI)
    wear: float | None = None
    handling_change_percent: float | None = None
    handling_change_signed_percent: float | None = None
    feasible: bool | None = None
    reason: str | None = None
    OPTIONAL = ("wear", "handling_change_percent", "handling_change_signed_percent", "feasible", "reason")


@dataclass(frozen=True)
class ParetoSection(Section):
    """results.json ``pareto``: the multi-objective search, its front and every trial."""

    handling: str  # understeer_gradient_change | yaw_rate_gain_change
    speed: float | None  # m/s, for the yaw-rate gain
    sampler: str
    seed: int
    storage: str
    metric_baseline: float  # the handling metric of the baseline (SI)
    n_trials: int
    n_complete: int
    n_failed: int
    n_infeasible: int
    baseline: ParetoPoint
    front: list[FrontDesign]  # sorted by handling change, then wear
    trials: list[ParetoTrial]
    optimum: ParetoPoint | None = None  # the single-objective optimum, with a design block
    stopped: Stopped | None = None  # timeout_s ended the search: the trials run of those asked
    OPTIONAL = ("optimum", "stopped")
