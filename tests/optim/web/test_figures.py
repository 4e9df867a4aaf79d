"""The interactive figures (``optim.web._figures``) read results.json through the typed core result: their traces
carry exactly the numbers results.json holds, read here by its keys, for the main study's run. Each figure is the
plain dict plotly.js reads: every builder's, for the shared runs, is what plotly.graph_objects validates it to, and
the grid of plots is make_subplots' own."""
import base64
import json
import math

import numpy as np
import pytest

from optim.results import SolveResult
from optim.stages.registry import STAGES
from optim.web._figures import core_result, objective_scan, roll_load_transfer, subplots, wear_vs_speed
from optim.web.report import run_figures


@pytest.fixture(scope="module")
def res(main_run):
    return json.loads((main_run / "results.json").read_text())


def test_the_core_result_reads_back_as_results_json_holds_it(res):
    core = core_result(res)
    assert isinstance(core, SolveResult) and core.maneuver.speeds == tuple(res["maneuver"]["speeds"])
    assert json.loads(json.dumps(core.to_dict())) == {k: res[k] for k in core.to_dict()}


def test_wear_per_axle_is_results_json_wear_against_speed_in_kmh(res):
    fig, = wear_vs_speed(res)
    names = [a["name"] for a in res["vehicle"]["axles"]]
    kmh = [v * 3.6 for v in res["maneuver"]["speeds"]]
    expected = [(f"{n}, {case}", [row[i] for row in res[case]["wear"]]) for case in ("baseline", "optimum")
                for i, n in enumerate(names)]
    assert [t["name"] for t in fig["data"]] == [name for name, _ in expected]
    for trace, (_, wear) in zip(fig["data"], expected):
        assert list(trace["x"]) == kmh and list(trace["y"]) == wear
    assert fig["layout"]["title"]["text"] == f"{res['study']}: wear per axle, {res['maneuver']['kind']} (dashed: baseline)"


def test_roll_load_transfer_is_results_json_transfer_in_kn_and_roll_angle_in_degrees(res):
    transfer, angle = roll_load_transfer(res)
    names = [a["name"] for a in res["vehicle"]["axles"]]
    cases = [c for c in ("baseline", "optimum") if "axle_load_transfer" in res[c]]
    assert cases and len(transfer["data"]) == len(cases) * len(names) and len(angle["data"]) == len(cases)
    for k, case in enumerate(cases):
        for i in range(len(names)):
            trace = transfer["data"][k * len(names) + i]
            assert list(trace["y"]) == pytest.approx([row[i] / 1e3 for row in res[case]["axle_load_transfer"]], rel=1e-15)
        assert list(angle["data"][k]["y"]) == pytest.approx([a * 180 / np.pi for a in res[case]["roll_angle"]], rel=1e-15)
    assert f"SRT {res['baseline']['rollover']['srt']:.3f} g" in transfer["layout"]["title"]["text"]


def test_objective_scan_is_results_json_scan_with_the_baseline_optimum_and_bound(res):
    fig, = objective_scan(res)
    scan, opt, var = res["scan"], res["optimum"], res["scan"]["variable"]
    ok = scan.get("feasible") or [True] * len(scan["grid"])
    line = fig["data"][0]
    assert list(line["x"]) == scan["grid"] and list(line["y"]) == [f if g else None for f, g in zip(scan["objective"], ok)]
    marks = {t["name"]: (t["x"][0], t["y"][0]) for t in fig["data"] if t["mode"] == "markers"}
    assert marks == {"baseline": (opt["design_baseline"][var], res["baseline"]["objective"]),
                     "IPOPT optimum (within the constraints)": (opt["design"][var], opt["objective"])}
    bound = [t for t in fig["data"] if t["name"] == "convex lower bound (any steering)"]
    assert res["bound"]["status"] == "optimal" and [list(t["y"]) for t in bound] == [[res["bound"]["bound"]] * 2]
    assert fig["layout"]["title"]["text"] == f"{res['study']}: {res['objective_spec']['measure']} objective against {var}"


def plain(v: object, digits: int = 15) -> object:
    """A figure's JSON as plain values: numpy arrays and plotly's typed arrays ({"dtype", "bdata"}) as lists, NaN as
    the string "nan", floats to ``digits`` significant digits."""
    if isinstance(v, dict):
        if "bdata" in v and "dtype" in v:
            a = np.frombuffer(base64.b64decode(v["bdata"]), v["dtype"])
            return plain(a.reshape(v["shape"]) if "shape" in v else a, digits)
        return {k: plain(x, digits) for k, x in v.items()}
    if isinstance(v, np.ndarray):
        return plain(v.tolist(), digits)
    if isinstance(v, (list, tuple)):
        return [plain(x, digits) for x in v]
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float):
        return "nan" if math.isnan(v) else float(f"{v:.{digits}g}")
    return v


def validated(fig: dict) -> dict:
    """``fig`` as plotly.graph_objects validates it (a property plotly does not know raises)."""
    import plotly.graph_objects as go

    return go.Figure(fig).to_dict()


def every_figure(run) -> list[tuple[str, dict]]:
    res = json.loads((run / "results.json").read_text())
    out = []
    for name, builder in STAGES.web_figures().items():
        if name in run_figures(run):
            built = builder(res, run)
            figs = built[0] if isinstance(built, tuple) else built
            out += [(f"{name}[{k}]", fig) for k, fig in enumerate(figs or [])]
    return out


def test_every_figure_of_the_shared_runs_is_what_plotly_graph_objects_validates_it_to(main_run, sweep_run, paper_run):
    """The page's figures are written without plotly's validation: each one's JSON is the validated one's, property
    by property (a wrong name, a string where plotly writes {"text": ...}, a named colour scale would differ)."""
    figs = [f for run in (main_run, sweep_run, paper_run) for f in every_figure(run)]
    assert len(figs) >= 8 + 8 + 3  # every builder of the three runs' pages: core, search, sweep, sensitivity, variants ...
    for name, fig in figs:
        assert plain(fig) == plain(validated(fig)), name


@pytest.mark.parametrize("rows, cols, kw", [
    (2, 2, dict(horizontal_spacing=0.1, vertical_spacing=0.14)),  # the step response
    (1, 2, dict(horizontal_spacing=0.04, shared_yaxes=True)),  # the variants' change
    (2, 3, dict(horizontal_spacing=0.05, vertical_spacing=0.16, shared_xaxes=True, shared_yaxes=True)),  # their cases
    (1, 3, dict(horizontal_spacing=0.05, vertical_spacing=0.1, shared_xaxes=True, shared_yaxes=True)),
    (1, 2, dict(horizontal_spacing=0.1)),  # the verdict's sensitivity
])
def test_a_grid_of_plots_is_laid_out_as_make_subplots_lays_it_out(rows, cols, kw):
    from plotly.subplots import make_subplots

    titles = [f"plot {k}" for k in range(rows * cols - (rows > 1))]  # a grid's last cell may have no plot title
    theirs = make_subplots(rows=rows, cols=cols, subplot_titles=titles, **kw).to_dict()["layout"]
    del theirs["template"]
    assert plain(subplots(rows, cols, titles, **kw), 12) == {"data": [], "layout": plain(theirs, 12)}


def test_load_transfer_at_a_routes_stations_is_points_not_a_line(res):
    """The same results with each speed at a curvature of its own (a route's equivalent stations): the traces are
    markers only, as for the PNG (tests/optim/reporting/test_plots.py); the main study's speed sweep keeps its lines."""
    route = json.loads(json.dumps(res))
    route["maneuver"]["curvature"] = [0.02 * (-1) ** k for k in range(len(route["maneuver"]["speeds"]))]
    for fig in roll_load_transfer(route):
        assert {t["mode"] for t in fig["data"]} == {"markers"}
        assert "equivalent station" in fig["layout"]["xaxis"]["title"]["text"]
    assert {t["mode"] for fig in roll_load_transfer(res) for t in fig["data"]} == {"lines+markers"}
