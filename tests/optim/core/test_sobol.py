"""Scrambled Sobol' points without scipy.stats (``optim.core._sobol``): scipy.stats.qmc's own points, bit for bit."""
import subprocess
import sys
import warnings

import numpy as np
import pytest

from optim.core._sobol import directions, scale, sobol


@pytest.fixture(scope="module")
def qmc():
    """scipy.stats.qmc, the reference, imported by the tests that use it (0.5 s of CPU, not at collection)."""
    from scipy.stats import qmc

    return qmc


@pytest.mark.parametrize("d", [1, 2, 3, 5, 8, 13])
@pytest.mark.parametrize("seed", [0, 1, 7, 2026])
def test_the_points_are_scipys_bit_for_bit(d, seed, qmc):
    for n in (0, 1, 2, 5, 16, 64, 100):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # scipy warns when n is not a power of two
            expected = qmc.Sobol(d, scramble=True, seed=seed).random(n)
        assert np.array_equal(sobol(d, n, seed), expected), (d, seed, n)


def test_random_base2_is_the_first_power_of_two_points(qmc):
    assert np.array_equal(sobol(4, 2**5, 3), qmc.Sobol(4, scramble=True, seed=3).random_base2(5))


def test_unscrambled_directions_give_the_textbook_sequence():
    # dimension 1: van der Corput in base 2 (in Gray-code order), dimension 2: x_k from v = 1/2, 3/4, 5/8, ...
    v = directions(2) / 2.0**30
    assert np.array_equal(v[0, :4], [0.5, 0.25, 0.125, 0.0625])
    assert np.array_equal(v[1, :3], [0.5, 0.75, 0.625])


def test_scale_is_qmc_scale(qmc):
    unit = sobol(3, 64, 0)
    lower, upper = np.array([0.1, -2.0, 3.0]), np.array([0.5, 4.0, 3.5])
    assert np.array_equal(scale(unit, lower, upper), qmc.scale(unit, lower, upper))


def test_it_does_not_import_scipy_stats():
    code = "import sys, optim.core._sobol as s; s.sobol(3, 8, 0); print('scipy.stats' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "False"
