"""The sweep's typed results: results.json ``sweep`` of a stored sweep (``RowSweep``) or of a reduced one
(``ReducedSweep``), each with its best designs (``SweepDesign``)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np

from optim.results import S, Section
from optim.runtime._deadline import Stopped


@dataclass(frozen=True)
class SweepDesign(Section):
    """One of the best sampled designs (feasible at every radius)."""

    design_index: int
    design: dict  # label -> value (SI)
    objective: float  # N m (the mean over the radii)
    objective_change_percent: float  # against the baseline design
    understeer_gradient: float  # rad s^2/m


class SweepSection(Section):
    """The typed ``sweep`` section: a ``RowSweep`` or a ``ReducedSweep``; ``from_dict`` picks by ``store``."""

    @classmethod
    def from_dict(cls: type[S], d: dict) -> S:
        if cls is SweepSection:
            kind = ReducedSweep if d.get("store") == "reduced" else RowSweep
            return cast(S, kind.from_dict(d))  # S is SweepSection here, of which both are subclasses
        return super().from_dict(d)


@dataclass(frozen=True)
class RowSweep(SweepSection):
    """results.json ``sweep`` of a stored sweep (``store: rows``): the run of ``optim.sweep._runner`` and the best designs.

    ``extra``: what a newer runner records beyond these fields (kept, in results.json, after them).
    """

    method: str
    n_designs: int
    n_rows: int
    rows_per_design: int
    values: list  # radii [m] or steering inputs [rad]
    value_column: str
    speeds: list  # m/s
    chunk_size: int
    n_chunks: int
    chunks_resumed: int
    chunks_computed: int
    backend: str
    executor: str
    wall_time: float  # s
    rows_per_second: float | None
    columns: list
    files: str
    design_files: str | None  # with design_table: true
    precision: str
    float_rtol: float
    compression: str
    bytes: int
    extra: dict
    n_feasible: int
    objective_baseline: float  # N m
    best: list[SweepDesign]
    stopped: Stopped | None = None  # the sweep stopped at its time limit: the rows done (the others: --resume)
    OPTIONAL = ("design_files", "stopped")


@dataclass(frozen=True)
class ReducedCounts(Section):
    """A reduced sweep's designs by outcome (every design counted once)."""

    designs: int
    feasible: int  # a steady state at every speed, the study's constraints met
    no_steady_state: int  # without a steady state at some speed
    constraint_broken: int  # a steady state everywhere, a constraint broken
    objective_not_finite: int  # feasible, but the objective is not a finite number


@dataclass(frozen=True)
class CoarseHistogram(Section):
    """A log histogram on equal log-width bins from the smallest to the largest value (for a figure)."""

    edges: list[float]  # bins + 1 edges (empty: no value)
    counts: list[int]


@dataclass(frozen=True)
class ObjectiveHistogram(Section):
    """The objective of the feasible designs: quantiles at ``quantile_levels`` and a coarse histogram."""

    quantiles: list[float | None]
    histogram: CoarseHistogram
    n: int  # values counted


@dataclass(frozen=True)
class WearHistogram(Section):
    """One axle's wear over the feasible designs x values x speeds: as ``ObjectiveHistogram``, and the zeros."""

    quantiles: list[float | None]
    histogram: CoarseHistogram
    n: int
    zero: int  # values at or below 0 (outside the log bins)


@dataclass(frozen=True)
class HeatMapMinima(Section):
    """For one pair of variables, the lowest objective of the feasible designs in each bin (None: no design)."""

    x: str  # variable label
    y: str
    x_edges: list[float]  # SI
    y_edges: list[float]
    minimum: list[list[float | None]]  # x bins x y bins


# ``wear`` stays a map (axle name -> its histograms): its keys are the vehicle's axles
@dataclass(frozen=True)
class SweepReduction(Section):
    """What a reduced sweep keeps (``optim.sweep._reduce.summarise``): counts, quantiles, histograms, heat-map minima."""

    counts: ReducedCounts
    quantile_levels: list[float]
    quantile_rtol: float  # the quantiles are within this of the exact ones, relative
    objective: ObjectiveHistogram
    wear: dict[str, WearHistogram]
    heat_maps: list[HeatMapMinima]


@dataclass(frozen=True)
class ReducedSweep(SweepSection):
    """results.json ``sweep`` of a reduced sweep (``store: reduced``): no rows; ``reduced`` holds the counts,
    quantiles, histograms and heat-map minima. ``extra``: as ``RowSweep``'s."""

    store: str  # "reduced"
    method: str
    n_designs: int
    n_points: int
    points_per_design: int
    values: list
    value_column: str
    speeds: list
    chunk_size: int
    n_chunks: int
    chunks_resumed: int
    chunks_computed: int
    backend: str
    executor: str
    wall_time: float
    points_per_second: float | None
    state_file: str
    extra: dict
    n_feasible: int
    objective_baseline: float
    best: list[SweepDesign]
    reduced: SweepReduction
    stopped: Stopped | None = None  # the sweep stopped at its time limit: the points done (the others: --resume)
    OPTIONAL = ("stopped",)


def best_designs(labels: list[str], index: np.ndarray, objective: np.ndarray, designs: np.ndarray, understeer: np.ndarray,
                 f_base: float) -> list[SweepDesign]:
    return [SweepDesign(int(i), dict(zip(labels, map(float, d))), float(f), 100.0 * (f - f_base) / f_base, float(u))
            for i, f, d, u in zip(index, objective, designs, understeer)]
