"""Per-station values to Parquet: ``route/<route>__<load case>.parquet`` in the run folder, one row per
station (the route's stations, the steady state and each axle's slip angle, friction work and wear; SI)."""
from __future__ import annotations

import io
from collections.abc import Iterable, Sequence

import numpy as np

from optim.routes import Route
from optim.routes._loadcases import LoadCase
from optim.routes._stations import Stations

AXLE_COLUMNS = ("slip_angles", "lateral_work", "longitudinal_work", "wear")  # per axle: <column>_<axle name>


def station_files(stations: Stations, x: Sequence[float] | np.ndarray, routes: Iterable[Route],
                  cases: Sequence[LoadCase]) -> dict[str, bytes]:
    """File name in the run folder -> Parquet bytes, per route and load case at design x."""
    # start-up time: pyarrow's Parquet writer loads only for a run that writes stations
    import pyarrow as pa
    import pyarrow.parquet as pq

    files = {}
    for r in routes:
        for lc in cases:
            st = stations.at(x, r, lc)
            cols = {"s": r.s, "ds": r.ds, "curvature": r.curvature, "speed": r.speed, "acceleration": r.acceleration,
                    "crossfall": r.crossfall, "grade": r.grade}
            if r.x is not None and r.y is not None:  # positions come as a pair
                cols.update(x=r.x, y=r.y)
            cols.update(steer=st["steer"].ravel(), beta=st["beta"].ravel())
            for i, a in enumerate(lc.vehicle.axles):
                for k in AXLE_COLUMNS:
                    cols[f"{k}_{a.name}"] = st[k][i]
            buf = io.BytesIO()
            pq.write_table(pa.table(cols), buf)
            files[f"route/{r.name}__{lc.name}.parquet"] = buf.getvalue()
    return files
