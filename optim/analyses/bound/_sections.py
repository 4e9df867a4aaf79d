"""The bound's typed results: results.json ``bound`` of a fixed-path study (``BoundSection``, or
``BoundStopped`` when the convex solver reached its time limit)."""
from __future__ import annotations

from dataclasses import dataclass

from optim.analyses.bound._engine import BoundResult
from optim.results import Section
from optim.runtime._deadline import Stopped

STOPPED = "stopped at its time limit"


@dataclass(frozen=True)
class BoundBasis(Section):
    """The model the bound is built on, against the study's, when they differ (the exact kinematics)."""

    kinematics: str  # the bound's: "small_angle"
    study_kinematics: str  # the study's
    applies: bool  # does it bound the study's objective?
    reason: str


# the relations below stay maps (axle name -> steer ratio): their keys are the study's steered axles
@dataclass(frozen=True)
class BoundSection(Section):
    """results.json ``bound``: the convex lower bound and the gaps of the baseline (and optimum) to it [N m]."""

    measure: str
    vehicle: str  # whose geometry and tyres: "optimum" or "baseline"
    steerable: list[str]  # axle names
    status: str
    bound: float
    baseline_objective: float
    baseline_gap: float
    baseline_gap_percent: float
    relation_baseline: dict[str, float | None]  # axle name -> fixed steer ratio s_j / s_ref (None where s_ref = 0)
    solution: BoundResult
    optimum_objective: float | None = None  # these four with a design block
    gap: float | None = None
    gap_percent: float | None = None
    relation_optimum: dict[str, float | None] | None = None
    basis: BoundBasis | None = None  # on the exact kinematics: the bound's model and whether it certifies the study's optimum
    OPTIONAL = ("optimum_objective", "gap", "gap_percent", "relation_optimum", "basis")


@dataclass(frozen=True)
class BoundStopped(Section):
    """results.json ``bound`` when the convex solver reached ``bound.timeout_s`` before converging: no bound."""

    measure: str
    status: str  # "stopped at its time limit"
    stopped: Stopped  # 0 of 1 convex programs finished
    solver: str
