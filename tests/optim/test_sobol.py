"""The engine's Sobol' sample is scipy's, bit for bit, and needs no scipy.stats import."""
import subprocess
import sys
import warnings

import numpy as np
import pytest
from scipy.stats import qmc

from optim import sobol


@pytest.mark.parametrize("d", [1, 2, 3, 7, 21])
@pytest.mark.parametrize("seed", [0, 1, 20261214])
def test_the_points_are_scipys_scrambled_sobol_points(d, seed):
    for n in (1, 2, 5, 64, 129):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # scipy warns for n not a power of two
            expected = qmc.Sobol(d, scramble=True, seed=seed).random(n)
        got = sobol.sample(d, n, seed)
        assert got.dtype == expected.dtype and got.shape == expected.shape
        assert np.array_equal(got, expected)


def test_scaling_onto_a_box_is_scipys():
    unit = sobol.sample(3, 16, 0)
    lower, upper = [-1.0, 0.3, 2.0], [4.0, 0.7, 2.5]
    assert np.array_equal(sobol.scale(unit, lower, upper), qmc.scale(unit, lower, upper))


def test_no_points_is_an_empty_sample():
    assert sobol.sample(2, 0, 0).shape == (0, 2)


def test_the_sample_does_not_import_scipy_stats():
    code = "import sys; from optim import sobol; sobol.sample(4, 64, 0); print('scipy.stats' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
