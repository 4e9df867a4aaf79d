"""The core's interactive figures (``optim.web._figures``) read results.json through the typed core result:
their traces carry exactly the numbers results.json holds, read here by its keys, for the main study's run."""
import json

import numpy as np
import pytest

from optim.results import SolveResult
from optim.web._figures import core_result, objective_scan, roll_load_transfer, wear_vs_speed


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
    assert [t.name for t in fig.data] == [name for name, _ in expected]
    for trace, (_, wear) in zip(fig.data, expected):
        assert list(trace.x) == kmh and list(trace.y) == wear
    assert fig.layout.title.text == f"{res['study']}: wear per axle, {res['maneuver']['kind']} (dashed: baseline)"


def test_roll_load_transfer_is_results_json_transfer_in_kn_and_roll_angle_in_degrees(res):
    transfer, angle = roll_load_transfer(res)
    names = [a["name"] for a in res["vehicle"]["axles"]]
    cases = [c for c in ("baseline", "optimum") if "axle_load_transfer" in res[c]]
    assert cases and len(transfer.data) == len(cases) * len(names) and len(angle.data) == len(cases)
    for k, case in enumerate(cases):
        for i in range(len(names)):
            trace = transfer.data[k * len(names) + i]
            assert list(trace.y) == pytest.approx([row[i] / 1e3 for row in res[case]["axle_load_transfer"]], rel=1e-15)
        assert list(angle.data[k].y) == pytest.approx([a * 180 / np.pi for a in res[case]["roll_angle"]], rel=1e-15)
    assert f"SRT {res['baseline']['rollover']['srt']:.3f} g" in transfer.layout.title.text


def test_objective_scan_is_results_json_scan_with_the_baseline_optimum_and_bound(res):
    fig, = objective_scan(res)
    scan, opt, var = res["scan"], res["optimum"], res["scan"]["variable"]
    ok = scan.get("feasible") or [True] * len(scan["grid"])
    line = fig.data[0]
    assert list(line.x) == scan["grid"] and list(line.y) == [f if g else None for f, g in zip(scan["objective"], ok)]
    marks = {t.name: (t.x[0], t.y[0]) for t in fig.data if t.mode == "markers"}
    assert marks == {"baseline": (opt["design_baseline"][var], res["baseline"]["objective"]),
                     "IPOPT optimum (within the constraints)": (opt["design"][var], opt["objective"])}
    bound = [t for t in fig.data if t.name == "convex lower bound (any steering)"]
    assert res["bound"]["status"] == "optimal" and [list(t.y) for t in bound] == [[res["bound"]["bound"]] * 2]
    assert fig.layout.title.text == f"{res['study']}: {res['objective_spec']['measure']} objective against {var}"
