"""Plots that do not mislead: change axes never blow round-off up to full scale, and changes are shares of a total."""
import numpy as np
import pytest

# _plots.plt is pyplot (Agg), loaded on first use: bound to a name of this module, collecting it (pytest looks at
# every name for fixtures) would load matplotlib in every test worker
from optim import _plots
from optim._plots import at_least, display_unit
from optim.analyses.variants._report import _share_of_reference


def test_a_change_of_round_off_is_drawn_as_no_change():
    fig, ax = _plots.plt.subplots()
    values = np.array([1e-14, -2e-14, 3e-15])
    ax.plot(values)
    at_least(ax, values)
    lo, hi = ax.get_ylim()
    assert lo <= -0.99 and hi >= 0.99  # the axis spans +/- 1 %, the curve lies flat on 0
    _plots.plt.close(fig)


def test_a_real_change_keeps_its_own_scale():
    fig, ax = _plots.plt.subplots()
    values = np.array([0.0, 5.0, 12.0])
    ax.plot(values)
    before = ax.get_ylim()
    at_least(ax, values)
    assert ax.get_ylim() == before
    _plots.plt.close(fig)


def test_stiffness_is_shown_in_kn_per_rad():
    assert display_unit("N/rad") == ("kN/rad", 1e-3)
    assert display_unit("m") == ("m", 1.0)


def test_variant_change_is_a_share_of_the_reference_total():
    """+79 000 % on an axle of 0.26 N m is, against a 3000 N m total, a change of about 7 % of the total."""
    ref = np.array([0.26, 1500.0, 1499.74])
    new = np.array([0.26 * 791.0, 1500.0, 1499.74])
    row = {"focus_axle_wear": {"k": new.tolist()}, "focus_change_percent": {"k": (100 * (new / ref - 1)).tolist()}}
    assert _share_of_reference(row, "k", 0) == pytest.approx(100 * (new[0] - ref[0]) / ref.sum(), rel=1e-9)
    assert _share_of_reference(row, "k", 1) == pytest.approx(0.0, abs=1e-9)
