"""The sweep stage in a whole run: results.json section, report, heat maps; and the heat-map binning."""
import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from optim import run as run_study
from optim.sweep._plots import edges, pair_minimum
from tests.optim.placeholder_figures import placeholder_figures
from tests.optim.sweep.test_resume import VEHICLE

# The heavy passenger vehicle's numbers without its tyre files and body: the tyres and turning-circle stages
# do not apply, so the run is the core, the sweep and the report, which is what is tested here
STUDY = """
study: sweep_stage
""" + VEHICLE.format() + """\
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
    - {name: Lt, bounds: [1.1, 2.0]}
  constraints:
    - {metric: understeer_gradient, max_rel_change: 0.25}
objective: {measure: max_axle}
sweep: {method: grid, levels: [141, 10], chunk_size: 300, best: 5}
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("stage")
    (tmp / "s.yaml").write_text(STUDY)
    with placeholder_figures(drawn=("optim.sweep._plots",)):  # the heat maps drawn, the core's placeholders
        run_study(tmp / "s.yaml", tmp / "out", {"progress": False})  # in-process: the CLI's own paths are tested in test_run.py
    return tmp / "out", json.loads((tmp / "out" / "results.json").read_text())


def test_results_section_and_report(run):
    out, res = run
    assert "tyres" not in res and "turning_circle" not in res
    s = res["sweep"]
    assert s["n_designs"] == 1410 and s["n_rows"] == 1410 * 3 and s["n_chunks"] == 5
    assert s["objective_baseline"] == pytest.approx(res["baseline"]["objective"], rel=1e-12)
    assert len(s["best"]) == 5
    objs = [b["objective"] for b in s["best"]]
    assert objs == sorted(objs)
    # IPOPT's optimum is a minimum over the same feasible set: no sampled design beats it, and a fine
    # grid over its two variables comes close to it
    f_opt = res["optimum"]["objective"]
    assert objs[0] >= f_opt * (1 - 1e-9)
    assert objs[0] <= f_opt * 1.01
    # the best row of the Parquet chunks (independent of the stage's ranking)
    t = pq.ParquetDataset(sorted(str(p) for p in (out / "sweep" / "chunks").glob("part-*.parquet"))).read()
    feas = t["feasible"].to_numpy()
    assert objs[0] == pytest.approx(t["objective"].to_numpy()[feas].min(), rel=0, abs=0)
    text = (out / "report.md").read_text()
    assert "## Design sweep" in text and "sweep_heat_maps.png" in text
    assert (out / "sweep_heat_maps.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_pair_minimum_is_the_minimum_in_each_bin():
    rng = np.random.default_rng(1)
    x, y, f = rng.uniform(0, 1, 500), rng.uniform(2, 3, 500), rng.normal(size=500)
    ex, ey = np.linspace(0, 1, 6), np.linspace(2, 3, 5)
    grid = pair_minimum(x, y, f, ex, ey)
    for j in range(4):
        for i in range(5):
            inside = (x >= ex[i]) & (x < ex[i + 1]) & (y >= ey[j]) & (y < ey[j + 1])
            assert grid[j, i] == (f[inside].min() if inside.any() else pytest.approx(np.nan, nan_ok=True))


def test_edges_give_one_bin_per_grid_level():
    levels = np.linspace(1.1, 2.0, 10)
    e = edges(np.repeat(levels, 3), 1.1, 2.0)
    assert len(e) == 11
    assert np.all((e[:-1] < levels) & (levels < e[1:]))
