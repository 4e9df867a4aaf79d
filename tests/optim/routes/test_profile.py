"""The speed profile never exceeds any of its limits, and reaches them where it can."""
import numpy as np

from optim.routes._profile import speed_profile


def test_profile_respects_every_limit():
    rng = np.random.default_rng(0)
    n = 4000
    ds = rng.uniform(0.5, 3.0, n)
    s = np.cumsum(ds) - ds / 2
    curvature = np.where(rng.random(n) < 0.1, rng.normal(0, 0.05, n), 0.0)
    curvature = np.convolve(curvature, np.ones(15) / 15, mode="same")
    limit = np.repeat(rng.choice([30, 40, 50, 80], n // 200), 200) / 3.6
    a_lat, a_acc, a_brk = 2.0, 1.0, 1.5
    stops = [0, 1234, n - 1]
    v, a = speed_profile(s, curvature, limit, a_lat, a_acc, a_brk, stops)
    tol = 1e-9
    assert np.all(v <= limit + tol)
    assert np.all(v**2 * np.abs(curvature) <= a_lat + tol)
    assert np.all(v[stops] == 0)
    # between stations: v^2 changes by at most 2 a ds, in both directions
    dv2 = np.diff(v**2) / np.diff(s)
    assert dv2.max() <= 2 * a_acc + tol
    assert dv2.min() >= -2 * a_brk - tol
    assert a.max() <= a_acc + tol and a.min() >= -a_brk - tol
    # and it is the classic forward-backward pass, written here as the per-station loop
    cap = np.minimum(limit, np.sqrt(a_lat / np.maximum(np.abs(curvature), 1e-12)))
    cap[stops] = 0.0
    fwd = cap.copy()
    for k in range(1, n):
        fwd[k] = min(cap[k], np.sqrt(fwd[k - 1] ** 2 + 2 * a_acc * (s[k] - s[k - 1])))
    bwd = fwd.copy()
    for k in range(n - 2, -1, -1):
        bwd[k] = min(fwd[k], np.sqrt(bwd[k + 1] ** 2 + 2 * a_brk * (s[k + 1] - s[k])))
    np.testing.assert_allclose(v, bwd, rtol=1e-9, atol=1e-9)


def test_constant_acceleration_from_standstill_by_hand():
    s = np.linspace(0.5, 999.5, 1000)
    v, a = speed_profile(s, np.zeros_like(s), np.full_like(s, 20.0), 2.0, 1.0, 2.0, stops=[0])
    ramp = s < 190
    np.testing.assert_allclose(v[ramp], np.sqrt(2 * 1.0 * (s[ramp] - s[0])), rtol=1e-12)
    assert v[-1] == 20.0
