"""Reduced sweeps give the stored sweep's answers on a common sample: counts, best designs, heat-map
minima exactly, quantiles within their stated tolerance; chunked, pooled and resumed alike."""
import itertools

import numpy as np
import pyarrow.parquet as pq
import pytest

from optim.pipeline import load_study
from optim.schema import SweepSpec
from optim.sweep import _compiled as compiled
from optim.sweep import _reduce as reduce
from optim.sweep._fused import FusedReducer, reduced_function
from optim.sweep._plots import pair_minimum
from optim.sweep._runner import run_sweep
from optim.sweep._sampling import samples
from optim.sweep._sections import SweepReduction
from tests.optim.placeholder_figures import placeholder_figures
from tests.optim.sweep.test_resume import VEHICLE

STUDY = """
study: reduce_check
vehicle: {preset: heavy_passenger_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
    - {name: Ld, bounds: [1.5, 2.5]}
    - {name: Lt, bounds: [1.1, 2.0]}
  constraints:
    - {metric: understeer_gradient, max_rel_change: 0.1}
objective: {measure: max_axle}
sweep: {method: sobol, points: 2500, seed: 3, chunk_size: 600, best: 7, radii: [120.0, 200.0]}
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    path = tmp_path_factory.mktemp("reduce") / "s.yaml"
    path.write_text(STUDY)
    return load_study(path)


@pytest.fixture(scope="module")
def stored(study, tmp_path_factory):
    """The stored sweep's rows, read back from its Parquet chunks."""
    folder = tmp_path_factory.mktemp("stored")
    _, store, D, model = run_sweep(study, study.block("sweep"), folder, "fp", workers=0, progress=False)
    t = pq.ParquetDataset(sorted(str(p) for p in store.chunks.glob("part-*.parquet"))).read().to_pandas()
    return t, D, model


@pytest.fixture(scope="module")
def reduced(study, tmp_path_factory):
    spec = study.block("sweep").model_copy(update={"store": "reduced"})
    return reduce.run_reduced(study, spec, tmp_path_factory.mktemp("red"), workers=0, progress=False)


def per_design(t, model):
    nv, ns = len(model.values), len(model.speeds)
    t = t.sort_values(["design_index", "radius", "speed"], kind="stable")
    feas = t["feasible"].to_numpy().reshape(-1, nv * ns).all(axis=1)
    steady = t["steady_state"].to_numpy().reshape(-1, nv * ns).all(axis=1)
    obj = t["objective"].to_numpy().reshape(-1, nv, ns)[:, :, 0].mean(axis=1)
    return t, feas, steady, obj


def test_designs_chunk_by_chunk_equal_the_whole_sample(study):
    bounds = [v.bounds for v in study.variables]
    whole = samples("sobol", bounds, 2500, None, 3)
    src = reduce.DesignSource.from_spec(study, study.block("sweep"))
    assert np.array_equal(np.vstack([src.chunk(a, min(a + 600, 2500)) for a in range(0, 2500, 600)]), whole)
    # a pool worker gets every other chunk: its engine skips the others' and never goes back
    skipped = [src.chunk(a, min(a + 600, 2500)) for a in (0, 1200, 2400, 600)]
    assert all(np.array_equal(part, whole[a:a + 600]) for part, a in zip(skipped, (0, 1200, 2400, 600)))
    grid = reduce.DesignSource.from_spec(study, SweepSpec(method="grid", levels=[4, 3, 5]))
    assert np.array_equal(np.vstack([grid.chunk(0, 7), grid.chunk(7, 60)]), samples("grid", bounds, None, [4, 3, 5]))


def test_counts_and_best_designs_equal_the_stored_sweep(stored, reduced):
    t, D, model = stored
    _, red, _, _ = reduced
    t, feas, steady, obj = per_design(t, model)
    assert red.counts["designs"] == len(D)
    assert red.counts["feasible"] == feas.sum() and 0 < feas.sum() < len(D)
    assert red.counts["no_steady_state"] == (~steady).sum()
    assert red.counts["constraint_broken"] == (steady & ~feas).sum()
    good = np.flatnonzero(feas)
    order = good[np.argsort(obj[good], kind="stable")][:7]
    assert red.best_index.tolist() == order.tolist()
    assert red.best_objective.tolist() == obj[order].tolist()
    assert np.array_equal(red.best_design, D[order])


def test_the_typed_reduction_is_what_results_json_holds_and_counts_the_stored_sweep(stored, reduced):
    import json

    t, D, model = stored
    _, red, rmodel, source = reduced
    held = json.loads(json.dumps(reduce.summarise(red, rmodel, source)))  # as results.json holds it
    r = SweepReduction.from_dict(held)
    assert list(r.to_dict()) == list(held) and json.loads(json.dumps(r.to_dict())) == held  # same keys, order, values
    _, feas, steady, _ = per_design(t, model)
    assert (r.counts.designs, r.counts.feasible, r.counts.no_steady_state, r.counts.constraint_broken) == (
        len(D), feas.sum(), (~steady).sum(), (steady & ~feas).sum())
    assert r.objective.n == feas.sum() and sum(r.objective.histogram.counts) == feas.sum()
    assert list(r.wear) == list(model.axles) and [(h.x, h.y) for h in r.heat_maps] == list(
        itertools.combinations(model.variables, 2))


def test_heat_map_minima_equal_the_stored_sweep(stored, reduced):
    t, D, model = stored
    _, red, _, source = reduced
    _, feas, _, obj = per_design(t, model)
    e = source.heat_edges()
    for (i, j), grid in zip(red.pairs, red.heat):
        expected = pair_minimum(D[feas, i], D[feas, j], obj[feas], e[i], e[j])
        assert np.array_equal(np.where(np.isfinite(grid), grid, np.nan), expected, equal_nan=True)


def test_quantiles_within_the_stated_tolerance(stored, reduced):
    t, D, model = stored
    _, red, _, _ = reduced
    t, feas, _, obj = per_design(t, model)
    rows_feasible = np.repeat(feas, len(model.values) * len(model.speeds))
    checks = [(red.objective_hist, obj[feas])]
    checks += [(h, t[f"wear_{a}"].to_numpy()[rows_feasible]) for a, h in zip(model.axles, red.wear_hist)]
    for hist, values in checks:
        assert hist.n + hist.nonpositive == values.size
        exact = np.quantile(values[values > 0], reduce.QUANTILES, method="inverted_cdf")
        got = np.array(hist.quantiles())
        assert np.all(np.abs(got - exact) <= reduce.QUANTILE_RTOL * exact)


def test_pool_and_resume_give_the_same_reduction(study, reduced, tmp_path, monkeypatch):
    _, red, _, _ = reduced
    spec = study.block("sweep").model_copy(update={"store": "reduced"})
    summary, pooled, _, _ = reduce.run_reduced(study, spec, tmp_path / "pool", workers=2, progress=False)
    assert summary["executor"].startswith("process pool")
    real, calls = reduce.reduce_chunk, []

    def dies_on_the_third(*args):
        calls.append(args[2])
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(reduce, "reduce_chunk", dies_on_the_third)
    with pytest.raises(KeyboardInterrupt):
        reduce.run_reduced(study, spec, tmp_path / "resume", workers=0, progress=False)
    monkeypatch.setattr(reduce, "reduce_chunk", real)
    summary, resumed, _, _ = reduce.run_reduced(study, spec, tmp_path / "resume", resume=True, workers=0, progress=False)
    assert summary["chunks_resumed"] == 2 and summary["chunks_computed"] == 3
    for other in (pooled, resumed):
        same_reduction(other, red)


def same_reduction(a, b):
    assert a.counts == b.counts
    assert a.best_index.tolist() == b.best_index.tolist() and a.best_objective.tolist() == b.best_objective.tolist()
    assert np.array_equal(a.best_design, b.best_design) and np.array_equal(a.best_understeer, b.best_understeer)
    assert all(np.array_equal(x, y) for x, y in zip(a.heat, b.heat))
    for x, y in zip([a.objective_hist, *a.wear_hist], [b.objective_hist, *b.wear_hist]):
        assert (x.start, x.nonpositive, x.nonfinite) == (y.start, y.nonpositive, y.nonfinite)
        assert np.array_equal(x.counts, y.counts)


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_the_fused_c_reducer_equals_numpy_over_casadis_map(study, reduced, tmp_path):
    _, red, model, _ = reduced
    assert model.resolved_backend() == "c"  # the fixtures ran the fused C loop (optim.sweep._fused)
    spec = study.block("sweep").model_copy(update={"store": "reduced", "backend": "casadi"})
    summary, numpy_red, _, _ = reduce.run_reduced(study, spec, tmp_path / "sobol", workers=0, progress=False)
    assert summary["backend"] == "casadi"
    same_reduction(red, numpy_red)
    # a grid: one heat-map bin per level (uneven counts per variable), one radius
    grid = spec.model_copy(update={"method": "grid", "points": None, "seed": 0, "levels": [36, 6, 5], "radii": [200.0],
                                   "chunk_size": 50})
    by = {b: reduce.run_reduced(study, grid.model_copy(update={"backend": b}), tmp_path / b, workers=0, progress=False)[1]
          for b in ("c", "casadi")}
    assert by["c"].counts["feasible"] > 0 and len(by["c"].heat[0]) == 6
    same_reduction(by["c"], by["casadi"])


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_what_the_fused_reducer_keeps_does_not_grow_with_the_designs(study, reduced):
    _, _, model, source = reduced
    fr = FusedReducer(model, source.heat_edges(), 7)
    kept = fr.state_bytes()
    n_axles, n_values = len(model.axles), len(model.values)
    # log histograms over every positive finite double's bin, the heat cells, the heap, one design's outputs
    cells = sum((len(e1) - 1) * (len(e2) - 1) for e1, e2 in itertools.combinations(source.heat_edges(), 2))
    bound = 8 * ((1 + n_axles) * (2047 * 2 ** reduce.MANTISSA_BITS + 4) + cells + 7 * (3 + len(model.variables))
                 + n_values * model.casadi_function.nnz_out(0) + 16)
    assert kept <= bound
    for n in (100, 2500):  # 25 times the designs: the same state
        fr.add(source.chunk(0, n), 0)
        assert fr.state_bytes() == kept
        red = fr.take()
        assert red.counts["designs"] == n and len(red.best_index) <= 7
        assert all(h.counts.size <= 2047 * 2 ** reduce.MANTISSA_BITS for h in [red.objective_hist, *red.wear_hist])


def test_the_stage_through_the_cli_stores_no_rows(tmp_path):
    import json

    from optim.cli import run_main

    # the heavy passenger vehicle's numbers without its tyre files and body: no tyres or turning-circle stage,
    # the run is the core, the reduced sweep and the report
    (tmp_path / "s.yaml").write_text(STUDY.replace("sobol, points: 2500", "sobol, store: reduced, points: 2500")
                                     .replace("vehicle: {preset: heavy_passenger_vehicle}\n", VEHICLE.format()))
    with placeholder_figures(drawn=("optim.sweep._plots",)):  # the heat maps drawn, the core's placeholders
        assert run_main([str(tmp_path / "s.yaml"), "--out", str(tmp_path / "out")]) == 0  # the CLI's entry, in-process
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    assert "tyres" not in res and "turning_circle" not in res
    s = res["sweep"]
    assert s["store"] == "reduced" and s["n_points"] == 2500 * 2 * 3 and len(s["best"]) == 7
    assert sum(s["reduced"]["counts"][k] for k in ("feasible", "no_steady_state", "constraint_broken")) == 2500
    assert not (tmp_path / "out" / "sweep" / "chunks").exists()
    report = (tmp_path / "out" / "report.md").read_text()
    assert "reduced: no rows stored" in report and "| objective [N m] (feasible designs) |" in report
    assert (tmp_path / "out" / "sweep_heat_maps.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_the_fused_reducers_heat_bins_are_numpys_searchsorted_at_on_and_beyond_the_edges(study, reduced):
    """Designs exactly on every edge, between them and outside the bounds (uneven and repeated edges):
    each feasible design's objective lands in numpy's bin (searchsorted side right, minus 1, clipped)."""
    _, _, model, _ = reduced
    rng = np.random.default_rng(5)
    L = reduced_function(model)[1]  # the layout of the outputs the fused reducer reads
    heat_edges = [np.array([0.0, 0.5, 0.5, 1.25, 2.0, 3.5]), np.linspace(-1.0, 1.0, 33), np.array([0.0, 1.0])]
    D = np.column_stack([rng.choice(np.concatenate([e, (e[:-1] + e[1:]) / 2, [e[0] - 1, e[-1] + 1]]), 4000)
                         for e in heat_edges])
    fr = FusedReducer(model, heat_edges, 5)
    ny, nv = fr.ny, len(model.values)
    Y = np.zeros((len(D), nv, ny))
    ns = len(model.speeds)
    Y[:, :, L["stability_margin"][0]:L["stability_margin"][0] + ns] = 1.0  # steady at every speed
    s, ng, _ = L["constraints"]
    Y[:, :, s:s + ng] = np.where(np.isfinite(model.lower), model.lower, np.where(np.isfinite(model.upper), model.upper, 0.0))
    Y[:, :, L["objective"][0]] = rng.uniform(1.0, 2.0, (len(D), 1))  # one per design, every value
    Y[:, :, L["wear"][0]:L["wear"][0] + len(model.axles) * ns] = 1.0
    fr.add_outputs(Y, D, 0)
    red = fr.take()
    assert red.counts["feasible"] == len(D) == 4000
    obj = Y[:, 0, L["objective"][0]]
    for (i, j), grid in zip(red.pairs, red.heat):
        bi = [np.clip(np.searchsorted(heat_edges[k], D[:, k], side="right") - 1, 0, len(heat_edges[k]) - 2) for k in (i, j)]
        expected = np.full(grid.shape, np.inf)
        np.minimum.at(expected, (bi[1], bi[0]), obj)
        assert np.array_equal(grid, expected)


SMALL = """
study: vector_check
vehicle: {preset: light_commercial_vehicle}
maneuver: {kind: fixed_path, radius: 150.0, speeds_kmh: [50]}
design:
  variables:
    - {name: steer, axle: rear, bounds: [-0.3, 0.3]}
    - {name: cornering_stiffness, axle: rear, bounds: [0.8e5, 2.0e5]}
  constraints:
    - {metric: understeer_gradient, max_rel_change: 0.1}
objective: {measure: max_axle}
sweep: {method: sobol, points: 4096, seed: 5, chunk_size: 1000, best: 9, radii: [100.0, 150.0], store: reduced}
"""


@pytest.mark.skipif(not reduce.vector_path(), reason="no vector path on this machine (AVX2 with FMA, libmvec)")
def test_a_large_sweep_on_linear_tyres_takes_the_vector_pass_with_the_fused_loops_answers(tmp_path, monkeypatch):
    """From ``VECTOR_MIN`` design-values a sweep on linear tyres is evaluated on the vector path, eight designs per
    instruction (four on AVX2), and reduced by the fused loop from those outputs, in process and on a pool alike:
    the counts, the best designs' ranks and the heat-map cells filled are the fused scalar loop's, the values
    within the vector path's last bits (1e-10 relative here), and the histograms count the same designs."""
    from optim.sweep._vector import vector_width

    path = tmp_path / "s.yaml"
    path.write_text(SMALL)
    study = load_study(path)
    spec = study.block("sweep")
    monkeypatch.setattr(reduce, "VECTOR_MIN", 10 ** 9)
    scalar_summary, scalar, _, _ = reduce.run_reduced(study, spec, tmp_path / "scalar", workers=0, progress=False)
    monkeypatch.setattr(reduce, "VECTOR_MIN", 4096 * 2)  # designs x radii: the threshold itself takes the vector pass
    runs = {w: reduce.run_reduced(study, spec, tmp_path / f"vector{w}", workers=w, progress=False) for w in (0, 2)}
    assert scalar_summary["vector_width"] == 0
    for summary, vec, _, _ in runs.values():
        assert summary["vector_width"] == vector_width()
        assert vec.counts == scalar.counts and 0 < vec.counts["feasible"] < vec.counts["designs"]
        assert vec.best_index.tolist() == scalar.best_index.tolist()
        assert np.array_equal(vec.best_design, scalar.best_design)  # the designs themselves: the inputs
        assert np.allclose(vec.best_objective, scalar.best_objective, rtol=1e-10, atol=0)
        assert np.allclose(vec.best_understeer, scalar.best_understeer, rtol=1e-10, atol=0)
        for x, y in zip(vec.heat, scalar.heat):
            assert np.array_equal(np.isfinite(x), np.isfinite(y))
            assert np.allclose(x[np.isfinite(x)], y[np.isfinite(y)], rtol=1e-10, atol=0)
        for x, y in zip([vec.objective_hist, *vec.wear_hist], [scalar.objective_hist, *scalar.wear_hist]):
            assert (x.n, x.nonpositive, x.nonfinite) == (y.n, y.nonpositive, y.nonfinite)
            assert np.allclose(x.quantiles(), y.quantiles(), rtol=reduce.QUANTILE_RTOL, atol=0)
    same_reduction(runs[0][1], runs[2][1])  # in process and on the pool: the same bits
