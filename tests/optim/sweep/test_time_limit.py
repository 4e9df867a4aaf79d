"""``sweep.timeout_s``: past the limit no chunk starts; the chunks done stand (rows equal to an
unlimited sweep's), the section says how far it got, and ``--resume`` computes the rest.

The clock is injected (each reading one second later), so the limit is reached after a known
number of chunks without waiting."""
import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from optim import Caches, run
from optim.cli import run_main
from optim.pipeline import load_study
from optim.runtime import _deadline as deadline
from optim.sweep import _reduce as reduce
from optim.sweep._runner import run_sweep
from tests.optim.clock import Ticking
from tests.optim.sweep.test_resume import STUDY

POINTS, CHUNK = 240, 8  # 30 chunks


def _study(tmp_path, limit=None, store=None):
    text = STUDY.format(points=POINTS, radius=200.0)
    extra = ", ".join(f"{k}: {v}" for k, v in (("timeout_s", limit), ("store", store)) if v is not None)
    if extra:
        text = text.replace("backend: casadi}", f"backend: casadi, {extra}}}")
    path = tmp_path / f"s-{limit}-{store}.yaml"
    path.write_text(text)
    return path


def _rows(store):
    return store.read().sort_by("design_index")


@pytest.fixture(scope="module")
def unlimited(tmp_path_factory):
    """The sweep without a limit, in-process (made once; the tests only read it): (summary, store)."""
    tmp = tmp_path_factory.mktemp("unlimited")
    study = load_study(_study(tmp))
    summary, store, _, _ = run_sweep(study, study.block("sweep"), tmp / "full", "fp", workers=0, progress=False)
    return summary, store


def test_a_stopped_sweep_holds_the_first_chunks_of_the_unlimited_one_and_a_resume_finishes_it(tmp_path, unlimited):
    full, full_store = unlimited
    assert "stopped" not in full
    study = load_study(_study(tmp_path, 2.5))  # readings 2 and 3 are within it, 4 is past: three chunks
    part, store, _, _ = run_sweep(study, study.block("sweep"), tmp_path / "part", "fp", workers=0, progress=False,
                                  clock=Ticking())
    rows_per_chunk = CHUNK * 3
    assert part["stopped"].to_dict() == {"timeout_s": 2.5, "done": 3 * rows_per_chunk, "total": POINTS * 3, "unit": "rows"}
    assert part["chunks_computed"] == 3 and store.done() == [0, 1, 2]
    assert _rows(store).equals(_rows(full_store).slice(0, 3 * rows_per_chunk))
    assert np.isfinite(_rows(store)["objective"].to_numpy()).all()
    # the rest with --resume (the same sweep: the limit is no part of its fingerprint)
    again, store, _, _ = run_sweep(study, study.block("sweep").model_copy(update={"timeout_s": 3600.0}), tmp_path / "part",
                                   "fp", resume=True, workers=0, progress=False)
    assert "stopped" not in again and again["chunks_resumed"] == 3 and again["chunks_computed"] == POINTS // CHUNK - 3
    assert _rows(store).equals(_rows(full_store))


def test_a_pool_stops_submitting_at_the_limit_and_keeps_what_was_in_flight(tmp_path):
    study = load_study(_study(tmp_path, 1.5))
    part, store, _, _ = run_sweep(study, study.block("sweep"), tmp_path / "pool", "fp", workers=2, progress=False,
                                  clock=Ticking())
    done = store.done()
    assert 1 <= len(done) < POINTS // CHUNK and part["stopped"].done == len(done) * CHUNK * 3
    assert part["chunks_computed"] == len(done)


def test_a_stopped_reduced_sweep_counts_the_designs_done_and_a_resume_equals_the_unlimited_one(tmp_path, unlimited):
    full_study = load_study(_study(tmp_path, store="reduced"))
    spec = full_study.block("sweep")
    _, full, _, _ = reduce.run_reduced(full_study, spec, tmp_path / "full", workers=0, progress=False)
    rows = unlimited[1]  # the stored rows of the same designs
    summary, part, _, _ = reduce.run_reduced(full_study, spec.model_copy(update={"timeout_s": 2.5}), tmp_path / "part",
                                             workers=0, progress=False, clock=Ticking())
    assert summary["stopped"].to_dict() == {"timeout_s": 2.5, "done": 3 * CHUNK * 3, "total": POINTS * 3, "unit": "points"}
    # the counts of the designs done, against the stored rows of the same designs
    t = rows.read(columns=["design_index", "feasible", "speed"]).sort_by("design_index").to_pandas()
    first = t[(t.design_index < 3 * CHUNK) & (t.speed == t.speed.iloc[0])]
    assert part.counts["designs"] == 3 * CHUNK and part.counts["feasible"] == int(first.feasible.sum())
    summary, resumed, _, _ = reduce.run_reduced(full_study, spec, tmp_path / "part", resume=True, workers=0, progress=False)
    assert "stopped" not in summary and summary["chunks_resumed"] == 3
    assert resumed.counts == full.counts
    assert np.array_equal(resumed.best_index, full.best_index) and np.array_equal(resumed.best_objective, full.best_objective)
    assert all(np.array_equal(a, b) for a, b in zip(resumed.heat, full.heat))


def test_a_generous_limit_changes_nothing_but_the_timings(tmp_path, unlimited):
    a, a_store = unlimited
    b_study = load_study(_study(tmp_path, 7 * 86400))
    b, b_store, _, _ = run_sweep(b_study, b_study.block("sweep"), tmp_path / "b", "fp", workers=0, progress=False)
    timings = ("wall_time", "rows_per_second")
    assert {k: v for k, v in a.items() if k not in timings} == {k: v for k, v in b.items() if k not in timings}
    assert _rows(a_store).equals(_rows(b_store))


def _no_nan(text):
    def refuse(name):
        raise AssertionError(f"{name} in results.json")
    return json.loads(text, parse_constant=refuse)


def _untimed(res):
    """results.json without timings, the resume's chunk counts and the provenance (the study files differ)."""
    s = {k: v for k, v in res["sweep"].items() if k not in ("wall_time", "rows_per_second", "chunks_resumed", "chunks_computed")}
    optimum = {**res["optimum"], "solver": {k: v for k, v in res["optimum"]["solver"].items() if k != "wall_time"}}
    return {**{k: v for k, v in res.items() if k != "provenance"}, "sweep": s, "optimum": optimum}


def test_a_run_stopped_at_the_limit_reports_it_and_a_resumed_run_equals_the_unlimited_one(tmp_path, monkeypatch):
    options = {"workers": 0, "figures": False, "progress": False}
    run(_study(tmp_path), tmp_path / "full", options)  # the reference, on graphs and solvers of its own
    full = _no_nan((tmp_path / "full" / "results.json").read_text())
    limited = _study(tmp_path, 2.5)
    # the stopped run and its resume share one owner of graphs and solvers: what is tested is the sweep's
    # limit and resume, and a shared solver solves as a fresh one does (tests/optim/solvers/test_ipopt_reuse.py)
    owner = Caches()
    monkeypatch.setattr(deadline, "now", Ticking())
    run(limited, tmp_path / "out", options, caches=owner)
    monkeypatch.undo()
    res = _no_nan((tmp_path / "out" / "results.json").read_text())
    assert res["sweep"]["stopped"] == {"timeout_s": 2.5, "done": 3 * CHUNK * 3, "total": POINTS * 3, "unit": "rows"}
    report = (tmp_path / "out" / "report.md").read_text()
    assert (f"**Stopped at its time limit** (`timeout_s: 2.5`): the section covers {3 * CHUNK * 3} of {POINTS * 3} rows "
            "(10 %). Rerun with `--resume`") in report
    best = [b["design_index"] for b in res["sweep"]["best"]]
    assert best and max(best) < 3 * CHUNK  # the best of the designs done
    files = sorted(str(p) for p in (tmp_path / "full" / "sweep" / "chunks").glob("part-*.parquet"))
    t = pq.ParquetDataset(files[:3]).read(columns=["objective", "feasible"]).to_pandas()
    assert res["sweep"]["best"][0]["objective"] == pytest.approx(t.objective[t.feasible].min(), rel=0, abs=0)
    limited.write_text(limited.read_text().replace("timeout_s: 2.5", "timeout_s: 3600"))
    run(limited, tmp_path / "out", {**options, "resume": True}, caches=owner)
    res = _no_nan((tmp_path / "out" / "results.json").read_text())
    assert "stopped" not in res["sweep"] and res["sweep"]["chunks_resumed"] == 3
    assert _untimed(res) == _untimed(full)


@pytest.mark.parametrize("value", ["0", "-1", "abc", ".nan"])
def test_a_bad_limit_is_one_line_naming_file_line_and_key_and_writes_nothing(tmp_path, capsys, value):
    path = tmp_path / "s.yaml"
    text = STUDY.format(points=POINTS, radius=200.0).replace("backend: casadi}", f"backend: casadi,\n  timeout_s: {value}}}")
    path.write_text(text)
    line = 1 + next(i for i, t in enumerate(text.splitlines()) if "timeout_s" in t)
    assert run_main([str(path), "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}:{line}: sweep.timeout_s: "), lines
    assert not (tmp_path / "out").exists()
