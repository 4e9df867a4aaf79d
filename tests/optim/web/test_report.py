"""report.html of a run folder: built from the folder alone, every figure interactive, bad input is one line."""
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from optim.compare import main as compare_main
from optim.web.report import main

INTERACTIVE = ("wear_vs_speed.png", "objective_scan.png", "search.png", "pareto_front.png", "bound_steer_relation.png",
               "roll_load_transfer.png")  # the main study's coach has the static roll model


def _figures(text):
    return re.findall(r'<div class="figure( static)?" data-figure="([^"]+)"', text)


def test_run_writes_report_html_with_every_png_interactive(main_run):
    text = (main_run / "report.html").read_text()
    md = (main_run / "report.md").read_text()
    pngs = re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", md)
    figs = _figures(text)
    assert [src for _, src in figs] == pngs  # every figure of report.md, in its place
    assert {src for static, src in figs if not static} == set(INTERACTIVE)
    # the same sections as report.md, in the same order
    assert re.findall(r"<h2 id=\"[^\"]+\">([^<]+)</h2>", text) == [
        h.replace("`", "") for h in re.findall(r"^## (.+)$", md, re.M)]
    assert "<script src=" not in text and "cdn" not in text.lower().split("<script type=\"text/javascript\">", 2)[0]


def test_rebuild_from_the_folder_is_identical(main_run, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(main_run, copy)
    (copy / "report.html").unlink()
    assert main([str(copy)]) == 0
    assert (copy / "report.html").read_bytes() == (main_run / "report.html").read_bytes()


def test_python_m_optim_report_rebuilds_nothing_and_names_the_command_that_does(main_run, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(main_run, copy)
    (copy / "report.html").unlink()
    before = sorted(p.name for p in copy.iterdir())
    proc = subprocess.run([sys.executable, "-m", "optim.report", str(copy)], capture_output=True, text=True, timeout=300,
                          cwd=Path(__file__).resolve().parents[3])
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "python -m optim.web.report RUN_DIR" in proc.stderr
    assert sorted(p.name for p in copy.iterdir()) == before


def test_hover_texts_have_the_design_and_axle_wear(main_run):
    res = json.loads((main_run / "results.json").read_text())
    text = (main_run / "report.html").read_text().replace("\\u003c", "<").replace("\\u003e", ">")  # plotly's JSON escapes
    r = res["pareto"]["front"][-1]
    design = "<br>".join(f"{k} = {v:.6g}" for k, v in r["design"].items())
    axles = "".join(f"<br>{a['name']}: {w:.5g} N m" for a, w in zip(res["vehicle"]["axles"], r["axle_wear"]))
    assert f"Pareto design, trial {r['number']}<br>{design}<br>wear per axle:{axles}" in text
    for t in res["search"]["trials"]:  # a search trial's hover: its design
        design = "<br>".join(f"{k} = {v:.6g}" for k, v in t["params"].items())
        assert f"trial {t['number']} ({t['state']})<br>{design}" in text


def test_sweep_heat_maps_and_sensitivity_are_interactive(sweep_run):
    text = (sweep_run / "report.html").read_text()
    figs = dict((src, static) for static, src in _figures(text))
    for src in ("sweep_heat_maps.png", "sensitivity_tornado.png", "sensitivity_sobol.png", "sensitivity_one_at_a_time.png"):
        assert figs[src] == ""
        assert (sweep_run / src).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # drawn by matplotlib in the figure process
    data = json.loads(re.search(r'<script type="application/json" id="sweep-data">(.*?)</script>', text).group(1))
    assert len(data["pairs"]) == 6  # 4 variables
    assert len(data["quantities"]) == 1 + 5  # the objective and the worst wear at each speed
    assert len(data["maps"]) == 6 * 6


def _err(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ")
    return err[0]


def test_folder_without_results_is_one_line_exit_2(tmp_path, capsys):
    assert main([str(tmp_path)]) == 2
    assert "no results.json" in _err(capsys)
    assert main([str(tmp_path / "nowhere")]) == 2
    assert "not a run folder" in _err(capsys)
    assert not list(tmp_path.iterdir())


def test_incomplete_run_is_one_line_exit_2(main_run, tmp_path, capsys):
    copy = tmp_path / "copy"
    shutil.copytree(main_run, copy, ignore=shutil.ignore_patterns("report.html"))
    (copy / "manifest.json").write_text(json.dumps({"status": "running"}))
    assert main([str(copy)]) == 2
    assert "not complete (status running)" in _err(capsys)
    (copy / "manifest.json").unlink()
    (copy / "results.json").write_text((main_run / "results.json").read_text()[:1000])  # cut short
    assert main([str(copy)]) == 2
    assert "unreadable results.json" in _err(capsys)
    assert not (copy / "report.html").exists()


def test_older_version_names_the_missing_fields(main_run, tmp_path, capsys):
    copy = tmp_path / "copy"
    shutil.copytree(main_run, copy, ignore=shutil.ignore_patterns("report.html"))
    res = json.loads((copy / "results.json").read_text())
    del res["provenance"]
    del res["baseline"]["handling"]
    (copy / "results.json").write_text(json.dumps(res))
    assert main([str(copy)]) == 2
    line = _err(capsys)
    assert "older version" in line and "baseline.handling, provenance" in line
    assert not (copy / "report.html").exists()


def test_paper_verdict_table_links_each_figures_section(paper_run, tmp_path):
    res = json.loads((paper_run / "results.json").read_text())
    text = (paper_run / "report.html").read_text()
    table = re.search(r'<h2 id="paper-verdict">Paper verdict</h2><table>(.*?)</table>', text, re.S).group(1)
    assert res["variants"]["finding"] in table and f">{res['variants']['verdict']}<" in table
    for kind in ("step_steer", "fixed_path"):
        checks = res["variants"]["checks"][kind]
        assert f"{sum(c['holds'] for c in checks)}/{len(checks)} checks hold" in table
    # the sections that hold a figure: the last heading before each figure
    headings = [(m.start(), m.group(1)) for m in re.finditer(r'<h[1-6] id="([^"]+)"', text)]
    with_figures = {next(h for pos, h in reversed(headings) if pos < m.start())
                    for m in re.finditer(r'<div class="figure', text)}
    links = set(re.findall(r'<a href="#([^"]+)"', table))
    assert links == with_figures and len(links) >= 3
    # the variants' wear changes are interactive: hover a bar for the variant's numbers
    figs = _figures(text)
    for kind in ("step_steer", "fixed_path"):
        assert ("", f"variants_{kind}.png") in figs and ("", f"variants_{kind}_absolute.png") in figs
    assert ("", "variants_change.png") in figs and ("", "variants_sensitivity.png") in figs
    plain = text.replace("\\u003c", "<").replace("\\u003e", ">")
    v = res["variants"]
    for name, case in v["cases"].items():
        if name != v["reference"]:
            r = case["kinds"]["fixed_path"]
            assert (f"{v['axles'][0]}: {r['axle_wear'][0]:.5g} N m (original {r['reference_axle_wear'][0]:.5g})"
                    f"<br>total change {r['total_change_percent']:+.2f} %") in plain
    out = tmp_path / "index.html"
    assert compare_main([str(paper_run), "--out", str(out)]) == 0
    index = out.read_text()
    href = re.search(r'<a href="([^"#]*)#paper-verdict">' + re.escape(res["variants"]["finding"]) + "</a>", index).group(1)
    assert (out.parent / href).resolve() == (paper_run / "report.html").resolve()


def test_compare_bad_run_is_one_line_per_run_exit_2(main_run, tmp_path, capsys):
    assert compare_main([str(main_run), str(tmp_path / "missing"), str(tmp_path), "--out", str(tmp_path / "i.html")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("error: ") for e in err)
    assert not (tmp_path / "i.html").exists()


def test_compare_a_folder_of_runs(main_run, paper_run, tmp_path):
    shutil.copytree(main_run, tmp_path / "main")
    shutil.copytree(paper_run, tmp_path / "paper" / "fig3")
    (tmp_path / "paper" / "README.md").write_text("not a run")
    assert compare_main([str(tmp_path)]) == 0
    index = (tmp_path / "index.html").read_text()
    assert 'href="main/report.html"' in index and 'href="paper/fig3/report.html"' in index
    assert 'href="paper/fig3/report.html#paper-verdict"' in index


@pytest.mark.parametrize("damage", [
    lambda r: r.update(vehicle=5),  # wrong types where the page reads
    lambda r: r["baseline"].update(wear="many"),
    lambda r: r["maneuver"].update(speeds=[]),
])
def test_malformed_results_are_one_line_exit_2(main_run, tmp_path, capsys, damage):
    copy = tmp_path / "copy"
    shutil.copytree(main_run, copy, ignore=shutil.ignore_patterns("report.html"))
    res = json.loads((copy / "results.json").read_text())
    damage(res)
    (copy / "results.json").write_text(json.dumps(res))
    assert main([str(copy)]) == 2 and compare_main([str(copy), "--out", str(tmp_path / "i.html")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("error: ") for e in err)
    assert not (copy / "report.html").exists() and not (tmp_path / "i.html").exists()


def test_a_figure_without_its_data_is_the_png_with_a_note(main_run, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(main_run, copy, ignore=shutil.ignore_patterns("report.html"))
    res = json.loads((copy / "results.json").read_text())
    del res["scan"]
    (copy / "results.json").write_text(json.dumps(res))
    assert main([str(copy)]) == 0
    text = (copy / "report.html").read_text()
    assert ('<div class="figure static" data-figure="objective_scan.png"><p class="note">Static figure: the '
            "interactive one could not be drawn from results.json (KeyError: &#x27;scan&#x27;).</p>"
            '<img alt="objective against the scanned variable" src="data:image/png;base64,') in text


def test_verdict_rows_of_variants_and_transient_blocks():
    from optim.web.report import verdict_rows

    results = {
        "variants": {"finding": "Fig. 3", "claim": "c3", "verdict": "holds",
                     "checks": {"step_steer": [{"holds": True}, {"holds": True}], "fixed_path": [{"holds": False}, {"holds": True}]}},
        "transient": {"finding": "Fig. 2a", "claim": "c2", "verdict": "does not hold", "checks": [{"holds": False}]},
        "other": {"finding": "", "verdict": ""},  # no claim judged: no row
    }
    rows = verdict_rows(results, lambda b: b["finding"])
    assert [r[:4] for r in rows] == [["Fig. 3", "c3", "2/2 checks hold", "1/2 checks hold"],
                                     ["Fig. 2a", "c2", "0/1 checks hold", "-"]]  # a step response: step_steer
    assert "does not hold" in rows[1][4] and "verdict-fails" in rows[1][4]


def test_a_failing_web_page_leaves_the_run_complete(tmp_path, monkeypatch, capsys):
    import optim.web.report
    from optim import run

    def broken(*args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(optim.web.report, "write_html", broken)
    # a small study: the page fails the same way after any run
    study = {"study": "web_fails", "vehicle": {"preset": "light_commercial_vehicle"},
             "maneuver": {"kind": "step_steer", "steer_deg": 1.0, "speeds_kmh": [20, 60]}}
    out = run(study, tmp_path / "run", {"progress": False, "figures": False}).out
    assert (out / "results.json").is_file() and not (out / "report.html").exists()
    assert "warning: report.html not written (RuntimeError: boom); rebuild it with python -m optim.web.report" in capsys.readouterr().err


def test_heat_map_bins_are_the_minimum_over_the_feasible_designs(sweep_run):
    """One map against a plain computation over all chunks at once (the page reads them one by one)."""
    import pyarrow.parquet as pq

    text = (sweep_run / "report.html").read_text()
    data = json.loads(re.search(r'<script type="application/json" id="sweep-data">(.*?)</script>', text).group(1))
    t = pq.read_table(sweep_run / "sweep" / "chunks").to_pydict()
    speed0 = min(t["speed"])
    bad = {d for d, ok in zip(t["design_index"], t["feasible"]) if not ok}
    rows = [k for k, (d, v) in enumerate(zip(t["design_index"], t["speed"])) if v == speed0 and d not in bad]
    x, y, f = (np.array([t[c][k] for k in rows]) for c in ("steer[front2]", "Ld", "objective"))
    allx, ally = np.array(t["steer[front2]"]), np.array(t["Ld"])
    ex, ey = np.linspace(allx.min(), allx.max(), 25), np.linspace(ally.min(), ally.max(), 25)
    want = np.full((24, 24), np.inf)
    for xi, yi, fi in zip(x, y, f):
        i, j = min(int(np.searchsorted(ex, xi, "right")) - 1, 23), min(int(np.searchsorted(ey, yi, "right")) - 1, 23)
        want[j, i] = min(want[j, i], fi)
    got = np.array([[np.inf if v is None else v for v in row] for row in
                    data["maps"]["steer[front2] / Ld|objective (all speeds)"]["z"]])
    assert data["feasible"] == len(set(t["design_index"])) - len(bad) == len(rows)
    assert np.array_equal(np.isinf(got), np.isinf(want)) and np.allclose(got[np.isfinite(got)], want[np.isfinite(want)])
