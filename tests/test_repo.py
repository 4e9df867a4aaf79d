"""The repository as shipped: it speaks of the engine only (no issue numbers, no account of how the
work was done), its committed plots stay within their size budget, run artefacts stay out of git,
and every benchmark writes its figures into docs/performance.md (and only there), whose goals table is
made from them.

References: ``git ls-files`` / ``git grep`` of the checkout, the files' sizes on disk, and a
benchmark's recorder run on a scratch page.
"""
from __future__ import annotations

import importlib.util
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PNG_BUDGET = 300_000  # bytes per committed PNG (the README's promise)

# How the work was done is no part of the project: issue and pull-request numbers, sessions, and the
# machine's own paths. (A pytest "session" scope is named in code as scope="session", not matched.)
FORBIDDEN = r"\bissue #?[0-9]+|\bPR #?[0-9]+|this session|previous session|last session|earlier session|/work/"

git = shutil.which("git")
needs_git = pytest.mark.skipif(git is None or not (ROOT / ".git").exists(), reason="not a git checkout")


def tracked(*patterns) -> list[str]:
    out = subprocess.run([git, "ls-files", "-z", *patterns], cwd=ROOT, capture_output=True, check=True)
    return [p for p in out.stdout.decode().split("\0") if p]


@needs_git
def test_no_issue_numbers_or_accounts_of_the_work_in_tracked_files():
    proc = subprocess.run([git, "grep", "-n", "-I", "-i", "-E", FORBIDDEN, "--", ".", ":!tests/test_repo.py"],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode in (0, 1), proc.stderr
    assert proc.stdout == "", "the project speaks of the engine only:\n" + proc.stdout[:3000]


def test_the_pattern_catches_what_it_should():
    for bad in ("the contract of issue 8", "see Issue #12", "what this session changed", "in the previous session",
                "written in /work/wt/docs", "--reduced-study /work/wt2/x/studies/a.yaml"):
        assert re.search(FORBIDDEN, bad, re.I), bad
    for fine in ("the session-scoped fixture", "issues: []", "the tissue 9"):
        assert not re.search(FORBIDDEN, fine, re.I), fine


@needs_git
def test_every_committed_png_is_within_its_budget():
    pngs = tracked("*.png")
    assert pngs, "the shipped reports have plots"
    big = {p: (ROOT / p).stat().st_size for p in pngs if (ROOT / p).stat().st_size > PNG_BUDGET}
    assert not big, f"PNGs above {PNG_BUDGET} bytes: {big}"


@needs_git
def test_run_artefacts_are_not_tracked():
    artefacts = re.compile(r"\.(json|parquet|journal|db|sqlite3|npz|bin|lock|log)$|/\.staging-|/chunks/")
    bad = [p for p in tracked("results") if artefacts.search(p)] + [p for p in tracked() if p.endswith(".bin")]
    assert not bad, bad


@needs_git
def test_the_gitignore_keeps_run_artefacts_out():
    probes = ["results/x/results.json", "results/x/sweep/chunks/part-00000.parquet", "results/x/search/optuna.journal",
              "results/x/sweep/reduced.npz", "results/x/.staging-1/run.json", "results/x/.lock", "runs/a/report.md",
              "chunk.bin", "results/x/report.html"]
    proc = subprocess.run([git, "check-ignore", "--no-index", *probes], cwd=ROOT, capture_output=True, text=True)
    assert set(proc.stdout.split()) == set(probes)
    kept = subprocess.run([git, "check-ignore", "--no-index", "results/x/report.md", "results/x/wear_vs_speed.png"],
                          cwd=ROOT, capture_output=True, text=True)
    assert kept.stdout == ""  # reports and plots of the shipped studies are committed


def _recorder():
    spec = importlib.util.spec_from_file_location("bench_record", ROOT / "benchmarks" / "_record.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_benchmark_records_into_its_block_of_the_performance_page():
    page = (ROOT / "docs" / "performance.md").read_text(encoding="utf-8")
    scripts = sorted(p for p in (ROOT / "benchmarks").glob("*.py") if not p.name.startswith("_"))
    assert scripts
    for script in scripts:
        name = script.stem
        assert f'record("{name}", main)' in script.read_text(encoding="utf-8"), name
        m = re.search(rf"<!-- benchmark: {name} -->\n(.*?)<!-- /benchmark: {name} -->", page, re.S)
        assert m, f"docs/performance.md has no block for {name}"
        assert re.match(r"Measured \d{4}-\d\d-\d\d .*UTC.* on .*load average", m.group(1)), name


def test_the_recorder_replaces_its_block_with_date_machine_load_and_tables(tmp_path, monkeypatch, capsys):
    rec = _recorder()
    page = tmp_path / "performance.md"
    page.write_text("# Performance\n\n<!-- benchmark: demo -->\nold figures\n<!-- /benchmark: demo -->\n\nafter\n")

    def main():
        print("# Demo\n\n| what | measured |\n|---|---|\n| x | 1.5 s |")

    monkeypatch.setattr("sys.argv", ["demo.py", "--repeats", "3"])
    rec.record("demo", main, page)
    text = page.read_text()
    assert "old figures" not in text and text.endswith("after\n")
    assert re.search(r"Measured \d{4}-\d\d-\d\d \d\d:\d\d UTC by `python benchmarks/demo.py --repeats 3` on .+ cores.+"
                     r"load average [\d.]+ at the start, [\d.]+ at the end", text)
    assert "#### Demo" in text and "| x | 1.5 s |" in text
    assert "| x | 1.5 s |" in capsys.readouterr().out  # printed as well

    rec.record("plain", lambda: print("solver  wall [s]\nIPOPT   0.03"), page)  # aligned text stays as printed
    assert "### `benchmarks/plain.py`" in page.read_text() and "```text\nsolver  wall [s]\nIPOPT   0.03\n```" in page.read_text()

    monkeypatch.setattr("sys.argv", ["demo.py", "--no-record"])
    before = page.read_text()
    rec.record("demo", main, page)
    assert page.read_text() == before


_GOALS_PAGE = """# Performance

<!-- goals -->
<!-- /goals -->

<!-- benchmark: fast -->
Measured 2026-01-02 03:04 UTC by `python benchmarks/fast.py` on X, 2 cores; load average 1.25 at the start, 1.5 at the end.

| study | wall [s] | goal | load |
|---|---|---|---|
| `a.yaml` | 2.19 | <= 3.0 s: met | 1.7 |
| `b.yaml` | 2.01 | - | 1.7 |

| study | ratio | goal |
|---|---|---|
| `a.yaml` | 2.19x | <= 1.8x: not met |
<!-- /benchmark: fast -->

<!-- benchmark: slow -->
Measured 2026-01-01 10:00-10:30 UTC on the 2-core machine; load average 0.6-2.0.

| what | goal | measured |
|---|---|---|
| route | <= 50 ms | 25.1 ms: 177x a loop |
| reuse | >= 5x | 4.7-5.3x over eight runs |
| steady states | >= 5e+06 points/s: 1.42x | 7.1e+06 |
| cache | no recompile | 0.02 s to load |
<!-- /benchmark: slow -->
"""


def test_the_goals_table_holds_every_goal_of_the_blocks_with_its_verdict_date_and_load():
    rows = [line.strip("|").split("|") for line in _recorder().goals_table(_GOALS_PAGE).splitlines()[2:]]
    got = [(r[0].strip(), r[1].strip(), r[4].strip(), r[5].strip(), r[6].strip()) for r in rows]
    assert got == [  # b.yaml has no goal ("-"): no row
        ("`fast`", "`a.yaml`", "yes", "2026-01-02 03:04 UTC", "1.25"),
        ("`fast`", "`a.yaml`", "no", "2026-01-02 03:04 UTC", "1.25"),
        ("`slow`", "route", "yes", "2026-01-01 10:00-10:30 UTC", "0.6-2.0"),
        ("`slow`", "reuse", "no", "2026-01-01 10:00-10:30 UTC", "0.6-2.0"),  # a range meets a floor only as a whole
        ("`slow`", "steady states", "yes", "2026-01-01 10:00-10:30 UTC", "0.6-2.0"),  # the goal cell's share
        ("`slow`", "cache", "-", "2026-01-01 10:00-10:30 UTC", "0.6-2.0"),  # nothing to compare: see the block
    ]
    assert "wall [s]: 2.19; load: 1.7" in rows[0][3]  # no "measured" column: the row's other cells


def test_writing_a_block_makes_the_goals_table_again(tmp_path):
    rec = _recorder()
    page = tmp_path / "performance.md"
    page.write_text(_GOALS_PAGE)
    rec.write_block("slow", "<!-- benchmark: slow -->\nMeasured 2026-02-03 04:05 UTC; load average 3.5.\n\n"
                            "| what | goal | measured |\n|---|---|---|\n| route | <= 50 ms | 75 ms |\n<!-- /benchmark: slow -->", page)
    table = re.search(r"<!-- goals -->\n(.*?)\n<!-- /goals -->", page.read_text(), re.S).group(1)
    assert "| `slow` | route | <= 50 ms | 75 ms | no | 2026-02-03 04:05 UTC | 3.5 |" in table
    assert "reuse" not in table and table.count("`fast`") == 2


def test_the_committed_goals_table_is_the_one_its_blocks_make():
    page = (ROOT / "docs" / "performance.md").read_text(encoding="utf-8")
    table = re.search(r"<!-- goals -->\n(.*?)\n<!-- /goals -->", page, re.S)
    assert table, "docs/performance.md has no goals table"
    assert table.group(1) == _recorder().goals_table(page)
