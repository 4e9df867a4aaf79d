"""The sweep's typed results: results.json ``sweep`` of a stored sweep (``RowSweep``) or of a reduced one
(``ReducedSweep``), each with its best designs (``SweepDesign``)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np

from optim._deadline import Stopped
from optim.results import S, Section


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
class ReducedSweep(SweepSection):
    """results.json ``sweep`` of a reduced sweep (``store: reduced``): no rows; ``reduced`` holds the counts,
    quantiles, histograms and heat-map minima (``optim.sweep._reduce.summarise``). ``extra``: as ``RowSweep``'s."""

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
    reduced: dict
    stopped: Stopped | None = None  # the sweep stopped at its time limit: the points done (the others: --resume)
    OPTIONAL = ("stopped",)


def best_designs(labels: list[str], index: np.ndarray, objective: np.ndarray, designs: np.ndarray, understeer: np.ndarray,
                 f_base: float) -> list[SweepDesign]:
    return [SweepDesign(int(i), dict(zip(labels, map(float, d))), float(f), 100.0 * (f - f_base) / f_base, float(u))
            for i, f, d, u in zip(index, objective, designs, understeer)]
