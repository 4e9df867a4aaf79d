"""The web pages in a real browser: Debian's headless Chromium driven by playwright.

Loads the main study's report.html, the sweep study's and an index page; checks the console has no
errors, every plot is drawn with the traces and points results.json implies, hovering a Pareto point
shows its design and per-axle wear, the heat-map control switches the map, and a plot of each page is painted
(its screenshot is not blank).
Skips with the reason where playwright or Chromium is missing or cannot start.
Screenshots go to $WEB_SCREENSHOTS (if set) or the test's temporary folder. The browser is the web tests'
shared one (tests/optim/web/conftest.py).
"""
import io
import json
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from optim.compare import main as compare_main

MIN_VARIANCE = 50.0  # grey-level variance of a screenshot [levels^2]; a blank page has 0


@pytest.fixture()
def shots(tmp_path):
    folder = Path(os.environ.get("WEB_SCREENSHOTS") or tmp_path)
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _open(tab, path=None):
    """The web tests' shared tab (conftest.py) showing ``path`` (copied to the tab's address; None: the page written
    there), every plot drawn, and the list its console errors and fetches go to from now on."""
    page, seen, address = tab
    if path is not None:
        shutil.copyfile(path, address)
    errors, requests = [], []
    seen["errors"], seen["requests"] = errors, requests
    page.goto(address.as_uri())
    errors.extend(f"fetched {u}" for u in requests if not u.startswith("file:"))
    n = page.evaluate("document.querySelectorAll('div.figure .plotly-graph-div').length")
    page.wait_for_function(f"document.querySelectorAll('.js-plotly-plot .main-svg').length >= {2 * n}")
    return page, errors


@pytest.fixture(scope="module")
def main_page(tab, main_run):
    """The main report, loaded once for the tests that look at it (the hover test, which zooms, comes last; the
    tests after them load their pages into the same tab)."""
    return _open(tab, main_run / "report.html")


def _plots(page) -> dict:
    """Each plot: traces in its data, traces drawn, points drawn per trace, drawn size."""
    return page.evaluate("""() => Object.fromEntries(Array.from(document.querySelectorAll('.js-plotly-plot')).map(gd => {
        const svg = gd.querySelector('.main-svg'), box = svg.getBoundingClientRect();
        const traces = Array.from(gd.querySelectorAll('.cartesianlayer .trace'));
        return [gd.id, {data: gd.data.length, visible: gd.data.filter(t => t.visible !== false).length,
                        drawn: traces.length, points: traces.map(t => t.querySelectorAll('.point').length),
                        images: gd.querySelectorAll('.hm image').length, width: box.width, height: box.height,
                        xtitle: (gd.querySelector('.xtitle') || {}).textContent}];
    }))""")


def _not_blank(page, path, plot):
    """The plot ``plot`` (a selector) is painted: its screenshot is not one grey level, which a blank one is. The page
    is shot whole only where $WEB_SCREENSHOTS keeps the shots for a person: Chromium paints a whole report
    (1400 x 12 000 px) in about 0.8 s of CPU, and a blank plot in a painted page would pass that shot's test anyway."""
    from PIL import Image

    # JPEG: a blank picture is one grey level in either format, and PNG costs Chromium about three times the CPU
    shot = page.locator(plot).first.screenshot(path=str(path.with_suffix(".plot.jpg")), type="jpeg", quality=80)
    grey = np.asarray(Image.open(io.BytesIO(shot)).convert("L"), float)
    assert grey.var() > MIN_VARIANCE, f"{plot} of {path.name} looks blank (variance {grey.var():.1f})"
    if os.environ.get("WEB_SCREENSHOTS"):
        page.screenshot(path=str(path), full_page=True, type="jpeg", quality=80)


def _search_groups(trials):
    groups = {"ok": 0, "infeasible": 0, "none": 0}
    for t in trials:
        v = t.get("value")
        groups["none" if not isinstance(v, (int, float)) else "ok" if t.get("feasible") else "infeasible"] += 1
    return [n for n in groups.values() if n]


def test_main_report_renders_every_plot(main_page, main_run, shots):
    res = json.loads((main_run / "results.json").read_text())
    page, errors = main_page
    plots = _plots(page)
    n_axles, n_speeds = len(res["vehicle"]["axles"]), len(res["maneuver"]["speeds"])
    p = res["pareto"]
    key = "handling_change_signed_percent"
    front = {(r["wear"], r[key]) for r in p["front"]}
    others = sum(1 for t in p["trials"] if t.get("feasible") and (t["wear"], t[key]) not in front)
    infeasible = sum(1 for t in p["trials"] if t.get("feasible") is False)
    groups = _search_groups(res["search"]["trials"])
    expected = {
        "fig-wear_vs_speed-0": (2 * n_axles, [n_speeds] * 2 * n_axles),  # baseline and optimum, each axle
        "fig-objective_scan-0": (4, [0, 1, 1, 0]),  # scan, baseline, optimum, convex bound
        "fig-search-0": (len(groups) + 2, groups + [0, 0]),  # trial groups, best so far, reported optimum
        "fig-search-1": (1 + len(res["search"]["candidates"]), [0] + [1] * len(res["search"]["candidates"])),
        "fig-bound_steer_relation-0": (3, [n_speeds, 0, 0]),
        "fig-pareto_front-0": (4 + bool(infeasible), [others, len(p["front"]), 1, 1] + ([infeasible] if infeasible else [])),
        "fig-roll_load_transfer-0": (2 * n_axles, [n_speeds] * 2 * n_axles),  # each axle's transfer, baseline and optimum
        "fig-roll_load_transfer-1": (2, [n_speeds] * 2),  # the roll angle, baseline and optimum
    }
    assert set(plots) == set(expected)
    for div, (n, points) in expected.items():
        got = plots[div]
        assert got["data"] == got["drawn"] == n, (div, got)
        assert got["points"] == points, (div, got)
        assert got["width"] > 300 and got["height"] > 300, (div, got)
    assert "speed [km/h]" in plots["fig-wear_vs_speed-0"]["xtitle"]
    _not_blank(page, shots / "report-main.jpg", "#fig-wear_vs_speed-0")
    assert errors == []


def test_hovering_a_pareto_point_shows_its_design_and_axle_wear(main_page, main_run, shots):
    res = json.loads((main_run / "results.json").read_text())
    page, errors = main_page
    # every point drawn (all traces), and the axes' ranges, in data units
    pts = page.evaluate("document.getElementById('fig-pareto_front-0').data.flatMap((t, i) => "
                        "t.x.map((x, j) => [i, j, x, t.y[j]]))")
    (x0, x1), (y0, y1) = page.evaluate("(() => { const l = document.getElementById('fig-pareto_front-0')._fullLayout;"
                                       " return [l.xaxis.range, l.yaxis.range]; })()")

    def isolation(p):  # Chebyshev distance to the nearest other point, in units of the axes' ranges
        return min(max(abs(p[2] - q[2]) / (x1 - x0), abs(p[3] - q[3]) / (y1 - y0)) for q in pts if q[:2] != p[:2])

    best = max((p for p in pts if p[0] == 1), key=isolation)  # the front's most isolated point
    m, (x, y) = isolation(best), best[2:]
    assert m > 0
    # zoom so that it is alone in the plot: every other point is at least 1.6 half-widths away
    page.evaluate(f"Plotly.relayout('fig-pareto_front-0', {{'xaxis.range': [{x - 0.3 * m * (x1 - x0)}, {x + 0.3 * m * (x1 - x0)}],"
                  f" 'yaxis.range': [{y - 0.3 * m * (y1 - y0)}, {y + 0.3 * m * (y1 - y0)}]}})")
    r = next(f for f in res["pareto"]["front"] if f["wear"] == y and f["handling_change_signed_percent"] == x)
    area = page.locator("#fig-pareto_front-0 .nsewdrag").first
    area.scroll_into_view_if_needed()
    box = area.bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)  # the point is the plot's centre
    label = page.locator("#fig-pareto_front-0 .hoverlayer .hovertext")
    label.wait_for()
    text = label.text_content()
    assert f"trial {r['number']}" in text
    for name, x in r["design"].items():
        assert f"{name} = {x:.6g}" in text
    for axle, w in zip(res["vehicle"]["axles"], r["axle_wear"]):
        assert f"{axle['name']}: {w:.5g} N m" in text
    page.screenshot(path=str(shots / "report-pareto-hover.png"))
    assert errors == []


def test_sweep_report_heat_map_control_and_sensitivity_bars(tab, sweep_run, shots):
    res = json.loads((sweep_run / "results.json").read_text())
    page, errors = _open(tab, sweep_run / "report.html")
    plots = _plots(page)
    n_par = len(res["sensitivity"]["local"]["parameters"])
    heat = plots["fig-sweep_heat_maps-0"]
    assert heat["data"] == 4 and heat["images"] == 1 and heat["drawn"] == 3  # the map (an image) and three marked designs
    assert heat["xtitle"] == "steer[front2] [-]"
    tornado = plots["fig-sensitivity_tornado-0"]
    assert tornado["data"] == len(res["sensitivity"]["local"]["outputs"]) and tornado["visible"] == 1
    assert tornado["points"] == [n_par]  # one bar per parameter, the objective's
    sobol = plots["fig-sensitivity_sobol-0"]
    assert sobol["visible"] == 2 and sobol["points"] == [len(res["sensitivity"]["sobol"]["parameters"])] * 2
    oat = res["sensitivity"]["one_at_a_time"]
    drawn = [sum(1 for row, ok in zip(oat["change_percent"]["objective"], oat["exists"]) if ok[j] and isinstance(row[j], float))
             for j in range(len(oat["percents"]))]
    assert plots["fig-sensitivity_one_at_a_time-0"]["visible"] == len(oat["percents"])
    assert plots["fig-sensitivity_one_at_a_time-0"]["points"] == drawn  # a bar per move with a steady state
    for div, got in plots.items():
        assert got["width"] > 300 and got["height"] > 300, (div, got)
    # the tornado's output menu: choose another output, its bars are the ones shown
    outputs = res["sensitivity"]["local"]["outputs"]
    menu = page.locator("#fig-sensitivity_tornado-0 .updatemenu-header-group")
    menu.scroll_into_view_if_needed()
    menu.click()
    page.locator("#fig-sensitivity_tornado-0 .updatemenu-dropdown-button", has_text=outputs[1]).click()
    page.wait_for_function("document.getElementById('fig-sensitivity_tornado-0').data[1].visible === true")
    assert page.evaluate("document.getElementById('fig-sensitivity_tornado-0').data.map(t => t.visible)") == [
        k == 1 for k in range(len(outputs))]
    before = page.evaluate("document.getElementById('fig-sweep_heat_maps-0').data[0].z")
    page.select_option("#sweep-pair", "Ld / Lt")
    page.wait_for_function("document.getElementById('fig-sweep_heat_maps-0').getAttribute('data-shown') === "
                           "'Ld / Lt|objective (all speeds)'")
    assert _plots(page)["fig-sweep_heat_maps-0"]["xtitle"] == "Ld [m]"
    page.select_option("#sweep-quantity", "worst axle's wear at 100 km/h")
    page.wait_for_function("document.getElementById('fig-sweep_heat_maps-0').getAttribute('data-shown') === "
                           "\"Ld / Lt|worst axle's wear at 100 km/h\"")
    after = page.evaluate("document.getElementById('fig-sweep_heat_maps-0').data[0].z")
    assert after != before
    data = json.loads(page.text_content("#sweep-data"))
    assert after == data["maps"]["Ld / Lt|worst axle's wear at 100 km/h"]["z"]
    _not_blank(page, shots / "report-sweep.jpg", "#fig-sweep_heat_maps-0")
    assert errors == []


def test_index_page_compares_runs(tab, main_run, sweep_run, shots):
    _, _, out = tab  # the index written at the tab's address: its links lead from there to the runs
    assert compare_main([str(main_run), str(sweep_run), "--out", str(out)]) == 0
    page, errors = _open(tab)
    plots = _plots(page)
    axles = [len(json.loads((r / "results.json").read_text())["vehicle"]["axles"]) for r in (main_run, sweep_run)]
    assert plots["fig-wear_change-0"]["data"] == 2 and plots["fig-wear_change-0"]["points"] == axles
    rows = page.locator("#study-diff + p + .scroll table tbody tr").count()
    assert rows > 0  # the sweep study differs from the main one
    assert page.locator("a[href$='report.html']").count() == 2
    _not_blank(page, shots / "index.jpg", "#fig-wear_change-0")
    assert errors == []


def test_optuna_dashboard_shows_the_runs_search(browser, main_run, dashboard, shots):
    res = json.loads((main_run / "results.json").read_text())
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    page.goto(f"{dashboard}/dashboard")
    card = page.get_by_text(re.compile(rf"^\d+\. {re.escape(res['study'])}$"))  # the study list: "0. <study>"
    card.wait_for()
    card.click()  # the study's page: its trial history plot
    page.wait_for_url(f"{dashboard}/dashboard/studies/*")
    page.locator(".js-plotly-plot .main-svg").first.wait_for()
    _not_blank(page, shots / "optuna-dashboard.jpg", ".js-plotly-plot")
    page.close()
