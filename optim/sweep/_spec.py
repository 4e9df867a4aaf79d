"""The ``sweep:`` block of a study file (pydantic, strict; ``optim.schema``'s field types)."""
from __future__ import annotations

from typing import Literal

from pydantic import model_validator

from optim.schema import Count, Real, Seed, Strict, short_list


class SweepSpec(Strict):
    """Batch sweep over the design variables' bounds, crossed with the speeds (and ``radii``)."""

    method: Literal["grid", "lhs", "sobol"] = "lhs"
    points: Count("sweep_points") | None = None  # designs (grid: levels = round(points^(1/n)))
    levels: Count("levels", 2) | short_list(Count("levels", 2)) | None = None  # grid only
    seed: Seed = 0
    chunk_size: Count("chunk_size") = 20000  # designs per Parquet chunk
    radii: short_list(Real("radius"), 1) | None = None  # m, fixed_path only
    backend: Literal["auto", "c", "casadi"] = "auto"  # compiled C (casadi codegen) or casadi's map
    best: Count("best") = 10  # rows of the report's table of best designs
    store: Literal["rows", "reduced"] = "rows"  # rows: Parquet chunks; reduced: only what the report needs, no rows
    precision: Literal["float64", "float32"] = "float64"  # stored rows' float columns
    compression: Literal["snappy", "none"] = "snappy"  # stored rows' Parquet compression
    design_table: bool = False  # stored rows: per-design values in a side table, not on every speed's row
    timeout_s: Real("timeout") = 86400.0  # no chunk starts after this long (the chunks done stand; --resume continues)

    @model_validator(mode="after")
    def _size(self) -> SweepSpec:
        if self.method == "grid":
            if self.points is None and self.levels is None:
                raise ValueError("method grid needs points or levels")
        else:
            if self.points is None:
                raise ValueError(f"method {self.method} needs points")
            if self.levels is not None:
                raise ValueError(f"levels is for method grid, not {self.method}")
        return self
