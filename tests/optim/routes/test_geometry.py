"""Curvature from positions: a sampled circle and a noisy clothoid, within 1 %."""
import numpy as np
import pytest
from scipy.special import fresnel

from optim.routes._geometry import curvature_stations


@pytest.mark.parametrize("radius,spacing", [(15.0, 0.5), (50.0, 2.0), (200.0, 5.0)])
def test_sampled_circle(radius, spacing):
    t = np.arange(0.0, 1.5 * np.pi, spacing / radius)
    window = 20.0
    s, ds, k, _, _, _ = curvature_stations(radius * np.cos(t), radius * np.sin(t), 1.0, window)
    inner = (s > window) & (s < s[-1] - window)
    assert np.abs(k[inner] * radius - 1.0).max() < 0.01
    assert ds.sum() == pytest.approx(radius * t[-1], rel=1e-3)


def test_noisy_clothoid():
    """kappa = s / A^2 (A^2 = 5000 m^2) over 250 m, points every 2 m with 5 cm noise."""
    a2, length = 5000.0, 250.0
    s_true = np.arange(0.0, length, 2.0)
    scale = np.sqrt(a2 * np.pi)
    fs, fc = fresnel(s_true / scale)
    rng = np.random.default_rng(7)
    x = scale * fc + rng.normal(0.0, 0.05, s_true.size)
    y = scale * fs + rng.normal(0.0, 0.05, s_true.size)
    window = 40.0
    s, _, k, _, _, _ = curvature_stations(x, y, 1.0, window)
    inner = (s > window) & (s < s[-1] - window)
    k_true = s / a2
    rms = np.sqrt(np.mean((k[inner] - k_true[inner]) ** 2))
    assert rms < 0.01 * k_true.max()
    # and the mean curvature (the heading change) is right within 1 %
    assert np.mean(k[inner]) == pytest.approx(np.mean(k_true[inner]), rel=0.01)


def test_closely_spaced_noisy_points_do_not_blow_up():
    """Points 5 cm apart with 2 cm noise on a straight: curvature stays near 0 (not ~ noise/spacing^2)."""
    rng = np.random.default_rng(3)
    x = np.arange(0.0, 25.0, 0.05)
    y = rng.normal(0.0, 0.02, x.size)
    _, _, k, _, _, _ = curvature_stations(x, y, 1.0, 20.0)
    assert np.abs(k).max() < 1e-3  # radius above 1 km
