"""The sweep's interactive figure in report.html (plotly): the heat maps, from the Parquet chunks, binned as
the PNG is, with a control for the pair of variables and the quantity (``optim.web.report``)."""
from __future__ import annotations

import itertools
import json
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from optim.sweep._plots import BINS, edges, pair_minimum
from optim.sweep._sections import SweepSection
from optim.web._figures import figure, layout, trace, update

if TYPE_CHECKING:
    import pyarrow as pa

    from optim.sweep._sections import ReducedSweep, RowSweep


# plotly's "Viridis", as plotly.graph_objects writes a named colour scale (plotly.colors.sequential.Viridis)
VIRIDIS = tuple((k / 9, c) for k, c in enumerate(("#440154", "#482878", "#3e4989", "#31688e", "#26828e", "#1f9e89", "#35b779",
                                                   "#6ece58", "#b5de2b", "#fde725")))


def sweep_data(res: dict, folder: Path) -> dict | None:
    """Heat-map grids of the sweep: for each pair of design variables and each quantity (the objective,
    the worst axle's wear at each speed), the minimum over the other variables in each bin of the
    feasible designs. Reads the Parquet chunks one at a time (memory bounded by the chunk size)."""
    import pyarrow.dataset as ds  # start-up time: pyarrow.dataset loads only when used (python -X importtime)

    sw = cast("RowSweep | ReducedSweep", SweepSection.from_dict(res["sweep"]))  # picks by store
    chunks = folder / "sweep" / "chunks"
    if not chunks.is_dir():
        return None
    labels = list(res["optimum"]["design"])
    dataset = ds.dataset(str(chunks), format="parquet")
    meta = json.loads((dataset.schema.metadata or {}).get(b"units", b"{}"))
    units = {lab: meta.get(lab, "-") for lab in labels}
    axles = [a["name"] for a in res["vehicle"]["axles"]]
    where = ds.field(sw.value_column) == sw.values[0] if sw.value_column else None  # several radii: the first
    speeds = sw.speeds

    def tables(columns: list[str]) -> Iterator[pa.Table]:
        for fragment in dataset.get_fragments():
            yield fragment.to_table(columns=columns, filter=where)

    # pass 1: infeasible designs, each variable's range and levels (a grid's levels are its bins)
    n = int(sw.n_designs)
    bad = np.zeros(n, bool)
    lo = {lab: np.inf for lab in labels}
    hi = {lab: -np.inf for lab in labels}
    levels: dict[str, set[float]] = {lab: set() for lab in labels}
    for t in tables(["design_index", "feasible", "speed", *labels]):
        idx = t["design_index"].to_numpy()
        bad[idx[~t["feasible"].to_numpy()]] = True
        for lab in labels:
            x = t[lab].to_numpy()
            if x.size:
                lo[lab], hi[lab] = min(lo[lab], float(x.min())), max(hi[lab], float(x.max()))
                if len(levels[lab]) <= BINS:
                    levels[lab].update(np.unique(x)[: BINS + 1].tolist())
    if not np.isfinite(list(lo.values())).all():
        return None
    ed = {lab: edges(np.array(sorted(levels[lab])), lo[lab], hi[lab]) if len(levels[lab]) <= BINS
          else np.linspace(lo[lab], hi[lab], BINS + 1) for lab in labels}
    # pass 2: bin minima, chunk by chunk
    quantities = ["objective (all speeds)"] + [f"worst axle's wear at {v * 3.6:g} km/h" for v in speeds]
    pairs = list(itertools.combinations(labels, 2))
    grids: dict[str, np.ndarray] = {}
    for t in tables(["design_index", "speed", "objective", *labels, *(f"wear_{a}" for a in axles)]):
        ok = ~bad[t["design_index"].to_numpy()]
        speed = t["speed"].to_numpy()
        wear = np.max(np.column_stack([t[f"wear_{a}"].to_numpy() for a in axles]), axis=1)
        for q, rows, f in [(quantities[0], speed == speeds[0], t["objective"].to_numpy())] + [
                (qk, speed == v, wear) for qk, v in zip(quantities[1:], speeds)]:
            sel = ok & rows & np.isfinite(f)
            if not sel.any():
                continue
            for a, b in pairs:
                z = pair_minimum(t[a].to_numpy()[sel], t[b].to_numpy()[sel], f[sel], ed[a], ed[b])
                key = f"{a} / {b}|{q}"
                grids[key] = z if key not in grids else np.fmin(grids[key], z)
    maps = {}
    for key, z in grids.items():
        a, b = key.split("|")[0].split(" / ")
        finite = z[np.isfinite(z)]
        maps[key] = {"x": ((ed[a][:-1] + ed[a][1:]) / 2).tolist(), "y": ((ed[b][:-1] + ed[b][1:]) / 2).tolist(),
                     "zmin": float(finite.min()), "zmax": float(np.percentile(finite, 95)),  # outliers saturate
                     "z": [[None if not np.isfinite(v) else float(v) for v in row] for row in z],
                     "xlabel": f"{a} [{units[a]}]", "ylabel": f"{b} [{units[b]}]", "pair": [a, b]}
    marks = {"IPOPT optimum": res["optimum"]["design"], "baseline": res["optimum"]["design_baseline"]}
    if sw.best:
        marks["best sampled"] = sw.best[0].design
    return {"pairs": [f"{a} / {b}" for a, b in pairs], "quantities": quantities,
            "maps": maps, "marks": marks, "feasible": int((~bad).sum()), "designs": n}


def sweep_heat_maps(res: dict, folder: Path | str | None) -> tuple[list[dict], dict] | None:
    data = sweep_data(res, Path(folder)) if folder else None
    if not data or not data["maps"]:
        return None
    key = f"{data['pairs'][0]}|{data['quantities'][0]}"
    m = data["maps"][key]
    fig = figure(trace("heatmap", x=m["x"], y=m["y"], z=m["z"], zmin=m["zmin"], zmax=m["zmax"], colorscale=VIRIDIS,
                               colorbar=dict(title=dict(text="min [N m]")),
                               hovertemplate="%{x:.4g}, %{y:.4g}<br>min %{z:.6g} N m<extra></extra>"))
    for k, (name, d) in enumerate(data["marks"].items()):
        a, b = m["pair"]
        fig["data"].append(trace("scatter", x=[d[a]], y=[d[b]], mode="markers", name=name,
                                 marker=dict(size=13, symbol=["circle-open", "square-open", "star"][k % 3],
                                             color=["cyan", "orange", "red"][k % 3], line=dict(width=2))))
    fig = layout(fig, f"{res['study']}: minimum over the other variables ({data['feasible']} feasible of "
                       f"{data['designs']} designs)", m["xlabel"], m["ylabel"], height=520)
    update(fig["layout"], dict(legend=dict(orientation="h", y=-0.18)))
    return [fig], data
