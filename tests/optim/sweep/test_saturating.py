"""The reduced sweep on Magic Formula tyres: the vectorised fast Newton pass gives the robust graph's
answers (counts, best designs, heat maps, histograms); a design it misses is solved again, counted, and
never taken from the fast pass."""
import casadi as ca
import numpy as np
import pytest

from optim.pipeline import load_study
from optim.sweep import _compiled as compiled
from optim.sweep import _reduce as reduce
from optim.sweep import _saturating as saturating
from optim.sweep._model import design_function, fast_schedule
from optim.sweep._reduce import fused_reducer

pytestmark = pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")

# Both routes stop at a residual of at most TOLERANCE (1e-12 of M g), so their states differ by up to
# about 1e-13 rad: the outputs agree to about 1e-12 relative (a small slip angle's wear to a few times that)
RTOL = 1e-10

# 256 designs in 2 chunks of 128 on 2 radii and 2 speeds: feasible and infeasible designs both occur, most pass
# the fast checks, and a chunk holds more than one block of the reducer (BLOCK 100 in the test that counts
# blocks); the graphs' building, not the points, is what costs here
STUDY = """
study: saturating_reduce_check
vehicle: {preset: ford_kuga, tyre_model: magic_formula, kinematics: exact}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [40, 100]}
design:
  variables:
    - {name: steer, axle: rear, bounds: [-0.05, 0.05]}
    - {name: cg_shift, bounds: [-0.1, 0.1]}
  constraints:
    - {metric: understeer_gradient, max_rel_change: 0.25}
objective: {measure: max_axle}
sweep: {method: sobol, store: reduced, points: 256, seed: 2, chunk_size: 128, best: 6, radii: [140.0, 200.0]}
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    path = tmp_path_factory.mktemp("sat") / "s.yaml"
    path.write_text(STUDY)
    return load_study(path)


@pytest.fixture(scope="module")
def runs(study, tmp_path_factory):
    """The reduced sweep on the fast route, and on the robust graph alone (the reference)."""
    spec = study.block("sweep")
    fast = reduce.run_reduced(study, spec, tmp_path_factory.mktemp("fast"), workers=0, progress=False)
    mp = pytest.MonkeyPatch()
    mp.setattr(reduce, "fast_pass", lambda model: None)
    try:
        robust = reduce.run_reduced(study, spec, tmp_path_factory.mktemp("robust"), workers=0, progress=False)
    finally:
        mp.undo()
    return fast, robust


def same_reduction(a, b):
    assert a.counts == b.counts
    assert np.array_equal(a.best_index, b.best_index)
    np.testing.assert_allclose(a.best_objective, b.best_objective, rtol=RTOL)
    np.testing.assert_allclose(a.best_design, b.best_design, rtol=0)
    for ha, hb in zip(a.heat, b.heat):
        assert np.array_equal(np.isinf(ha), np.isinf(hb))
        np.testing.assert_allclose(ha[np.isfinite(ha)], hb[np.isfinite(hb)], rtol=RTOL)
    for ha, hb in zip([a.objective_hist, *a.wear_hist], [b.objective_hist, *b.wear_hist]):
        assert (ha.start, ha.nonpositive, ha.nonfinite) == (hb.start, hb.nonpositive, hb.nonfinite)
        assert np.array_equal(ha.counts, hb.counts)


def test_the_fast_graph_is_a_fraction_of_the_robust_one(runs):
    model = runs[0][2]
    fast = saturating.fast_reduced_function(model).n_instructions()
    assert fast < 0.35 * model.casadi_function.n_instructions()  # 3 evaluations of the formula against 19 Newton steps


def test_the_fast_pass_takes_fewer_steps_at_the_lower_speed(runs, study):
    """40 km/h on the smaller radius, 140 m: 0.88 m/s^2, 8.6 % of mu g (the tyres' |PDY1| LMUY, 1.05 at the
    file's nominal load, 1.0489 at the axles' static loads), one Chebyshev step; 100 km/h (5.5 m/s^2, 54 %)
    the full fast schedule. Fewer steps, fewer operations."""
    assert fast_schedule(study, [140.0, 200.0]) == ("fast_chebyshev", "fast")
    assert [t.friction_coefficient() for t in study.vehicle.tyre_setup().tyres] == pytest.approx([1.0489] * 2, abs=5e-5)
    graded = ca.Function.deserialize(runs[0][2].fast_function).n_instructions()
    assert graded < 0.95 * design_function(study, "fast")[0].n_instructions()


def test_fast_route_gives_the_robust_graph_s_answers(runs):
    (s_fast, r_fast, model, _), (s_rob, r_rob, _, _) = runs
    assert model.fast_function and s_fast["resolved_designs"] == r_fast.resolved
    assert 0 < r_fast.counts["feasible"] < r_fast.counts["designs"]  # the sample has both kinds
    assert r_fast.counts["no_steady_state"] + r_fast.counts["constraint_broken"] > 0
    same_reduction(r_fast, r_rob)


def test_a_chunk_whose_first_block_the_fast_pass_mostly_misses_goes_on_the_robust_graph(runs, study, monkeypatch,
                                                                                        tmp_path):
    (_, _, model, _), (_, r_rob, _, _) = runs
    calls = []

    def missing(self, D):
        calls.append(len(D))
        return np.full((len(D), len(self.values), self.ny), np.nan), np.zeros(len(D), bool)

    monkeypatch.setattr(saturating.FastPass, "evaluate", missing)
    monkeypatch.setattr(reduce, "BLOCK", 100)
    summary, red, _, _ = reduce.run_reduced(study, study.block("sweep"), tmp_path, workers=0, progress=False)
    assert calls == [100, 100]  # the first block of each of the 2 chunks; the other blocks: robust alone
    assert summary["resolved_designs"] == red.resolved == 256
    same_reduction(red, r_rob)


def test_fast_states_equal_the_robust_ones_where_they_pass_the_checks(runs):
    _, _, model, source = runs[0]
    D = source.chunk(0, source.n)
    fused = fused_reducer(model, 6, source.heat_edges())
    Y, ok = saturating.fast_pass(model).evaluate(D)
    ref = fused.evaluate(D)  # the robust graph, casadi's C
    assert ok.mean() > 0.5
    np.testing.assert_allclose(Y[ok], ref[ok], rtol=RTOL, atol=1e-12)


def test_scalar_fast_pass_equals_the_vector_one(runs):
    _, _, model, source = runs[0]
    D = source.chunk(0, 203)  # not a multiple of the vector width
    Yv, okv = saturating.fast_pass(model).evaluate(D)
    Ys, oks = saturating.FastPass(model, vector=False).evaluate(D)
    assert np.array_equal(okv, oks)
    np.testing.assert_allclose(Yv[okv], Ys[oks], rtol=1e-12, atol=1e-12)


def test_a_missed_design_is_solved_again_and_counted_never_used(runs, monkeypatch):
    (_, _, model, source), (_, r_rob, _, _) = runs
    D = source.chunk(0, source.n)
    fused, fast = fused_reducer(model, 6, source.heat_edges()), saturating.fast_pass(model)
    passed = fast.evaluate(D)[1]
    bad = np.arange(len(D)) % 3 == 0
    real = saturating.FastPass.evaluate

    def failing(self, D):
        Y, ok = real(self, D)
        Y[bad] = np.nan  # what a failed Newton pass could leave behind
        return Y, ok & ~bad  # and the checks' verdict on it

    monkeypatch.setattr(saturating.FastPass, "evaluate", failing)
    fused.take()  # a fresh state
    assert saturating.reduce_block(fused, fast, D, 0) == np.count_nonzero(bad | ~passed)
    same_reduction(fused.take(), r_rob)


def test_a_design_s_fast_state_does_not_depend_on_its_place_in_the_block(runs):
    _, _, model, source = runs[0]
    D = source.chunk(0, 203)
    fast = saturating.fast_pass(model)
    Y, ok = fast.evaluate(D)
    for a, b in ((5, 12), (200, 203), (0, 1)):
        Ys, oks = fast.evaluate(D[a:b])
        assert np.array_equal(oks, ok[a:b]) and np.array_equal(Ys, Y[a:b], equal_nan=True)
    batch = fast.batch
    out = batch(D, fast.values[0], threads=2)  # two threads split the block: the same bits
    assert all(np.array_equal(x, y, equal_nan=True) for x, y in zip(out, batch(D, fast.values[0])))
