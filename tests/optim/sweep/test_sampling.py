"""Sample counts, bounds and the stratification that defines each method (checked by counting)."""
import itertools

import numpy as np
import pytest

from optim.sweep._sampling import samples

BOUNDS = [(0.3, 1.0), (1.5, 2.5), (280e3, 460e3)]


def test_grid_is_the_full_factorial_of_the_levels():
    X = samples("grid", BOUNDS, levels=[3, 4, 2])
    assert X.shape == (24, 3)
    axes = [np.linspace(lo, hi, k) for (lo, hi), k in zip(BOUNDS, [3, 4, 2])]
    expected = {tuple(p) for p in itertools.product(*axes)}
    assert {tuple(r) for r in X} == expected  # every combination once, bounds included
    assert len({tuple(r) for r in X}) == 24


def test_grid_from_points_uses_equal_levels():
    X = samples("grid", BOUNDS[:2], points=100)
    assert X.shape == (100, 2)
    assert len(np.unique(X[:, 0])) == 10 and len(np.unique(X[:, 1])) == 10


@pytest.mark.parametrize("method", ["lhs", "sobol"])
def test_random_methods_count_bounds_and_seed(method):
    X = samples(method, BOUNDS, points=1000, seed=3)
    assert X.shape == (1000, 3)
    lo, hi = np.array(BOUNDS).T
    assert np.all(X >= lo) and np.all(X <= hi)
    assert np.array_equal(X, samples(method, BOUNDS, points=1000, seed=3))
    assert not np.array_equal(X, samples(method, BOUNDS, points=1000, seed=4))


@pytest.mark.parametrize("method,n", [("lhs", 1000), ("sobol", 1024)])
def test_one_sample_per_stratum_of_each_variable(method, n):
    """Latin hypercube: each of the n equal slices of every variable's range holds exactly one
    sample. The first 2^m scrambled Sobol points have the same property (a (0, m, 1)-net per axis)."""
    X = samples(method, BOUNDS, points=n, seed=0)
    for j, (lo, hi) in enumerate(BOUNDS):
        slot = np.floor((X[:, j] - lo) / (hi - lo) * n).astype(int)
        assert np.array_equal(np.sort(slot), np.arange(n))
