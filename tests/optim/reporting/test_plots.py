"""Plots that do not mislead: change axes never blow round-off up to full scale, and changes are shares of a total."""
import numpy as np
import pytest

from optim.analyses.variants._report import _share_of_reference

# _plots.plt is pyplot (Agg), loaded on first use: bound to a name of this module, collecting it (pytest looks at
# every name for fixtures) would load matplotlib in every test worker
from optim.reporting import _plots
from optim.reporting._plots import at_least, display_unit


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


def _ink_margins(png: bytes) -> tuple[int, int, int, int]:
    """Blank rows/columns (no pixel darker than 250 in any channel) at the top, bottom, left and right of a PNG."""
    import io

    from PIL import Image

    ink = (np.asarray(Image.open(io.BytesIO(png)).convert("RGB")) < 250).any(axis=2)
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    return rows[0], ink.shape[0] - 1 - rows[-1], cols[0], ink.shape[1] - 1 - cols[-1]


def _clipped(fig) -> list[str]:
    """What of ``fig`` reaches past its canvas: each axes with everything it draws (ticks, labels, title, legend)
    and the figure's own texts and legends; empty for a figure with nothing clipped."""
    renderer = fig.canvas.get_renderer()
    parts = [(ax.get_title() or "axes", ax.get_tightbbox(renderer)) for ax in fig.axes]
    parts += [(t.get_text(), t.get_window_extent(renderer)) for t in [*fig.texts, fig._suptitle] if t is not None and t.get_text()]
    parts += [("legend", leg.get_window_extent(renderer)) for leg in fig.legends]
    box = fig.bbox
    return [name for name, bb in parts if bb.x0 < box.x0 or bb.x1 > box.x1 or bb.y0 < box.y0 or bb.y1 > box.y1]


def test_a_title_wider_than_the_canvas_is_wrapped_inside_it_with_every_word(monkeypatch):
    from optim.reporting._figures import DPI
    from optim.reporting._plots import to_png

    monkeypatch.setattr(_plots.plt, "close", lambda fig: None)  # the figure is looked at after it is drawn

    words = "per-axle wear change (speed-weighted sums), as a share of the reference's total wear, per speed and axle"
    fig, axes = _plots.plt.subplots(1, 2, figsize=(6.0, 3.0))
    assert fig.dpi == DPI  # made at the PNG's resolution, so the layout measures the texts that are drawn
    axes[1].set_title(words)
    fig.suptitle("a study with a long name: " + words, fontsize=10)
    png = to_png(fig)
    assert _clipped(fig) == []
    assert " ".join(axes[1].get_title().split()) == words and "\n" in axes[1].get_title()  # wrapped, no word lost
    assert min(_ink_margins(png)) >= 4  # the pixels agree: a blank frame all round
    assert png[16:24] == (int(6.0 * DPI)).to_bytes(4, "big") + (int(3.0 * DPI)).to_bytes(4, "big")


def test_a_title_that_fits_is_left_on_one_line():
    from optim.reporting._plots import to_png

    fig, ax = _plots.plt.subplots(figsize=(7.5, 4.5))
    ax.set_title("objective against steer[front2]")
    to_png(fig)
    assert ax.get_title() == "objective against steer[front2]"


def test_the_core_figures_keep_every_text_inside_the_canvas(monkeypatch):
    """The wear figure with its change panel and long labels, the scan with an infeasible band: nothing clipped."""
    from optim.reporting import _plots as plots

    drawn = []
    monkeypatch.setattr(plots.plt, "close", drawn.append)
    speeds, axles = [20, 40, 60, 80, 100], ["front1", "front2", "rear1", "rear2"]
    base = np.outer([0.1, 1.0, 10.0, 100.0, 1000.0], [1.0, 2.0, 3.0, 4.0])
    pngs = [plots.wear_vs_speed(speeds, axles, {"baseline": base, "optimum": 0.9 * base}, "heavy_passenger_vehicle_unequal: "
                                "wear per axle, fixed_path", weights=[0.2] * 5, objective=float(base.sum())),
            plots.objective_scan("steer[front2]", "-", np.linspace(0.3, 1.0, 41), np.linspace(3.6e3, 3.4e3, 41),
                                 {"baseline": (0.69, 3.5e3), "IPOPT optimum (within the constraints)": (0.8, 3.47e3)},
                                 "heavy_passenger_vehicle_unequal: max_axle objective against steer[front2]",
                                 feasible=np.linspace(0.3, 1.0, 41) < 0.8),
            plots.roll_load_transfer(speeds, axles, {"baseline": 1e3 * base[:, :4] / 100}, 0.41, "load transfer per axle")]
    assert len(drawn) == 3
    for fig, png in zip(drawn, pngs):
        assert _clipped(fig) == [], fig.axes[0].get_title()
        assert min(_ink_margins(png)) >= 4


def test_the_layout_measures_the_texts_at_the_resolution_they_are_drawn(monkeypatch):
    """Made, laid out and saved at one resolution: every text extent is measured at the PNG's dpi, so the draw
    reuses the layout's extents (matplotlib caches them per renderer and dpi) and lays out what it measured."""
    import matplotlib.text

    from optim.reporting._figures import DPI
    from optim.reporting._plots import objective_scan

    measured = []
    metrics = matplotlib.text._get_text_metrics_with_cache

    def spy(renderer, text, fontprop, ismath, dpi):  # matplotlib passes the last two by keyword
        measured.append((text, dpi))
        return metrics(renderer, text, fontprop, ismath=ismath, dpi=dpi)

    monkeypatch.setattr(matplotlib.text, "_get_text_metrics_with_cache", spy)
    objective_scan("steer[front2]", "-", [0.3, 0.6, 1.0], [3.0e3, 2.9e3, 3.4e3], {"optimum": (0.6, 2.9e3)}, "scan")
    assert measured and {dpi for _, dpi in measured} == {DPI}


def test_panel_titles_wider_than_their_panels_do_not_overlap(monkeypatch):
    """Three panels, each titled with a long design (the variants' case grid): each title is wrapped within its own
    panel, so no two titles share a pixel column."""
    from optim.reporting._plots import to_png

    monkeypatch.setattr(_plots.plt, "close", lambda fig: None)
    fig, axes = _plots.plt.subplots(1, 3, figsize=(14.4, 4.4), sharey=True)
    for ax, case in zip(axes, ("original", "front-heavy", "tandem-heavy")):
        ax.set_title(f"{case}: roll_stiffness[front1] = 600000 N m/rad, roll_stiffness[rear1] = 500000 N m/rad", fontsize=9)
    to_png(fig)
    renderer = fig.canvas.get_renderer()
    spans = [ax.title.get_window_extent(renderer) for ax in axes]
    for ax, bb in zip(axes, spans):
        assert ax.bbox.x0 - 0.5 <= bb.x0 and bb.x1 <= ax.bbox.x1 + 0.5
    assert all(a.x1 < b.x0 for a, b in zip(spans, spans[1:]))
    assert _clipped(fig) == []


def test_a_y_label_longer_than_its_axes_is_wrapped_within_their_height(monkeypatch):
    """A change axis labelled with its full basis (the variants' sensitivity figure): wrapped, every word kept."""
    from optim.reporting._plots import to_png

    monkeypatch.setattr(_plots.plt, "close", lambda fig: None)
    label = "wear change of 'engine optimum' [% of the reference's total wear]"
    fig, axes = _plots.plt.subplots(1, 2, figsize=(12.0, 4.2))
    for ax in axes:
        ax.set_ylabel(label, fontsize=9)
    fig.suptitle("fig6: sensitivity of the verdict to original steer gain of front2 [-]", fontsize=10)
    png = to_png(fig)
    for ax in axes:
        bb = ax.yaxis.label.get_window_extent(fig.canvas.get_renderer())
        assert ax.bbox.y0 - 0.5 <= bb.y0 and bb.y1 <= ax.bbox.y1 + 0.5
        assert " ".join(ax.get_ylabel().split()) == label and "\n" in ax.get_ylabel()
    assert _clipped(fig) == [] and min(_ink_margins(png)) >= 4


def _pixels(png: bytes) -> np.ndarray:
    import io

    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))


def _matplotlib_png(build, rect=None) -> bytes:
    """The same figure the plain matplotlib way: tight layout, then savefig (its own PNG writer, its own title placement)."""
    import io

    fig = build()
    fig.tight_layout(rect=rect)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi)
    _plots.plt.close(fig)
    return buf.getvalue()


def _titled(offset: bool, top_ticks: bool = False):
    def build():
        fig, axes = _plots.plt.subplots(1, 2, figsize=(5.0, 2.4))  # small: two draws per case
        for k, ax in enumerate(axes):
            y = 1e6 + np.linspace(0.0, 3.0, 5) if offset else np.linspace(0.0, 3.0, 5) ** 2
            ax.plot(np.arange(5), y, "o-", ms=3, label="a curve")
            ax.set_title(f"panel {k}: a title", loc="left" if k else "center")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [N]")
            ax.legend(fontsize=8)
            if top_ticks:
                ax.xaxis.tick_top()
        return fig
    return build


@pytest.mark.parametrize("offset, top_ticks", [(False, False), (True, False), (False, True)],
                         ids=["titles-over-plain-axes", "y-offset-text-under-the-title", "x-ticks-on-top"])
def test_a_figure_has_the_pixels_matplotlib_draws_for_it(offset, top_ticks):
    """Titles kept where the layout put them only where nothing rises above the axes: with a y offset text
    ("1e6", which pushes the title up) or ticks on top, matplotlib places them in the draw as it would. Either way
    the PNG has exactly the pixels of matplotlib's own tight layout and savefig."""
    build = _titled(offset, top_ticks)
    fig = build()
    ours, theirs = _plots.to_png(fig), _matplotlib_png(build)
    assert np.array_equal(_pixels(ours), _pixels(theirs))
    placed_by_the_draw = [ax._autotitlepos is not False for ax in fig.axes]  # matplotlib 3.x's flag (False: kept)
    assert placed_by_the_draw == [offset or top_ticks] * 2


def test_an_opaque_figure_is_written_as_rgb_and_the_same_pixels_give_the_same_bytes():
    import io

    from PIL import Image

    png = _plots.to_png(_titled(False)())
    assert Image.open(io.BytesIO(png)).mode == "RGB"
    assert _plots.to_png(_titled(False)()) == png  # a rerun writes the same file


def test_a_transparent_image_keeps_its_alpha():
    rgba = np.zeros((6, 8, 4), np.uint8)
    rgba[..., 0] = 200
    rgba[2:4, 3:5, 3] = 255  # an opaque patch on a transparent ground
    assert np.array_equal(_pixels(_plots.encode_png(rgba)), rgba)
    opaque = rgba.copy()
    opaque[..., 3] = 255
    assert np.array_equal(_pixels(_plots.encode_png(opaque)), opaque)


def test_a_layout_within_a_rect_measures_each_axes_once_and_lays_out_as_matplotlib_does(monkeypatch):
    """A figure legend below two rows of panels (rect= leaves it room): matplotlib's tight layout makes two passes
    there, each measuring every axes; here the second reads the first's measures, and the PNG has exactly the
    pixels of matplotlib's own fig.tight_layout(rect=...) and savefig."""
    from matplotlib.axes import Axes

    def build():
        fig, axes = _plots.plt.subplots(2, 2, figsize=(5.0, 3.6))  # small: two draws
        for k, ax in enumerate(axes.flat):
            ax.plot(np.arange(4), np.arange(4) ** (k + 1), label=f"curve {k}")
            ax.set_title(f"panel {k}")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [N]" if k % 2 else "y [N m]")  # labels that fit: nothing wrapped, one layout
        fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="lower center")
        return fig

    rect = (0, 0.08, 1, 1)
    theirs = _matplotlib_png(build, rect=rect)
    measured = []
    own = Axes.get_tightbbox

    def counting(self, *args, **kwargs):
        measured.append(self)
        return own(self, *args, **kwargs)

    monkeypatch.setattr(Axes, "get_tightbbox", counting)
    fig = build()
    axes = list(fig.axes)
    ours = _plots.to_png(fig, rect=rect)
    assert sorted(map(axes.index, measured)) == [0, 1, 2, 3]  # once each (matplotlib's own layout: twice each)
    assert np.array_equal(_pixels(ours), _pixels(theirs))


def test_load_transfer_at_a_routes_stations_is_points_not_a_line(monkeypatch):
    """A route's equivalent stations each have their own curvature (one may bend the other way): the figure marks
    each one and joins none, where a speed sweep on one bend is drawn as lines."""
    from optim.reporting import _plots as plots

    drawn = []
    monkeypatch.setattr(plots.plt, "close", drawn.append)
    speeds, axles = [17.1, 68.7, 80.0, 27.9], ["front", "rear"]
    transfer = {"baseline": [[4e3, 5e3], [15e3, 6e3], [12e3, 5e3], [-15e3, -6e3]], "optimum": [[4e3, 5e3]] * 4}
    plots.roll_load_transfer(speeds, axles, transfer, 0.5, "route", stations=True)
    plots.roll_load_transfer(speeds, axles, transfer, 0.5, "sweep")
    route, sweep = (fig.axes[0].get_lines() for fig in drawn)
    assert len(route) == len(sweep) == 4
    assert {line.get_linestyle() for line in route} == {"None"} and all(line.get_marker() in ("o", "s") for line in route)
    assert "None" not in {line.get_linestyle() for line in sweep}
    assert "equivalent station" in drawn[0].axes[0].get_xlabel() and "equivalent" not in drawn[1].axes[0].get_xlabel()
