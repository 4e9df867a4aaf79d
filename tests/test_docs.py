"""The documents cannot drift from the reports: every number that README.md and docs/ quote from a
shipped study is the number its committed report gives at the quoted place (``optim.docs``), the
README and the findings quote every decimal they give, and benchmark figures (with their date and
load) stand only in docs/performance.md.

References: the committed reports themselves (results/*/report.md), and hand-written reports and
documents in a scratch tree for the mechanism.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from optim import docs

ROOT = Path(__file__).resolve().parents[1]


def test_every_quote_agrees_with_its_committed_report():
    changed, errors = docs.sync(write=False)
    assert not errors, "\n".join(errors)
    assert not changed, "run `python -m optim.docs` (the reports changed):\n" + "\n".join(changed)


def test_the_main_pages_quote_the_reports():
    n = {d.name: len(docs.quotes(d)) for d in docs.documents()}
    assert n["README.md"] >= 4 and n["findings.md"] >= 40


REPORT = """# Study `x`

Optimum under `fixed_path`: **steer[front2] = 1.0000** (original 0.6937, +44.16 %); front1 -16.61 %, front2 +28.69 %.

## Optimum

Objective 3584.61 -> 3474.52 N m (-3.07 %).

## Bound

Objective 1,234 N m; s_2 = 0.5 at 2e-05.
"""


@pytest.fixture
def tree(tmp_path):
    root = tmp_path.resolve()
    (root / "results" / "x").mkdir(parents=True)
    (root / "results" / "x" / "report.md").write_text(REPORT)
    (root / "docs").mkdir()
    return root


@pytest.mark.parametrize("title, expected", [
    ("*steer[front2] =", "1.0000"),
    ("(original #2", "+44.16"),  # 0.6937, +44.16: the k-th number after the phrase
    ("%, front2", "+28.69"),  # the digit of a name (front2, s_2) is no number
    ("Optimum > Objective #2", "3474.52"),
    ("Optimum > Objective #3", "-3.07"),
    ("Bound > Objective", "1,234"),
    ("Bound > at", "2e-05"),
])
def test_a_title_points_at_one_number_of_the_report(title, expected):
    assert docs.value(REPORT, title) == expected


@pytest.mark.parametrize("title, problem", [
    ("Objective", "occurs 2 times"),  # ambiguous without its section
    ("Nowhere > Objective", "0 sections"),
    ("not in the report", "occurs 0 times"),
    ("Bound > at #2", "fewer than 2 numbers"),
])
def test_an_ambiguous_or_lost_place_is_an_error(title, problem):
    with pytest.raises(docs.QuoteError, match=re.escape(problem)):
        docs.value(REPORT, title)


def test_sync_rewrites_a_changed_number_and_check_reports_it(tree):
    page = tree / "docs" / "page.md"
    page.write_text('The objective falls by [-2.50 %](../results/x/report.md "Optimum > Objective #3") and\n'
                    'the gain is [1.0000](../results/x/report.md "*steer[front2] =").\n')
    changed, errors = docs.sync(tree, write=False)
    assert not errors and len(changed) == 1 and "-2.50 % -> -3.07 %" in changed[0]
    assert "-2.50 %" in page.read_text()  # a check changes nothing
    docs.sync(tree)
    assert page.read_text().startswith('The objective falls by [-3.07 %](../results/x/report.md "Optimum > Objective #3")')
    assert docs.sync(tree, write=False) == ([], [])


def test_a_quote_whose_place_is_lost_fails(tree):
    (tree / "README.md").write_text('[3.0](results/x/report.md "Tyres > limit")\n[2](results/y/report.md "a")\n')
    changed, errors = docs.sync(tree, write=False)
    assert not changed and len(errors) == 2
    assert "README.md:1" in errors[0] and "0 sections" in errors[0]
    assert "README.md:2" in errors[1] and "no report" in errors[1]


def test_fresh_reports_in_another_folder_can_be_checked_before_they_are_committed(tree, tmp_path_factory):
    fresh = tmp_path_factory.mktemp("fresh").resolve()
    (fresh / "x").mkdir()
    (fresh / "x" / "report.md").write_text(REPORT.replace("-3.07 %", "-4.00 %"))
    (tree / "README.md").write_text('[-3.07 %](results/x/report.md "Optimum > Objective #3")\n')
    assert docs.sync(tree, write=False) == ([], [])
    changed, _ = docs.sync(tree, write=False, results=fresh)
    assert len(changed) == 1 and "-3.07 % -> -4.00 %" in changed[0]


def _prose(text: str) -> str:
    """The text without code blocks, inline code, quotes and link targets."""
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    text = re.sub(r"`[^`\n]*`", "", text)
    text = docs.QUOTE.sub("", text)
    text = re.sub(r"\b(Python|YAML) \d+(\.\d+)*", "", text)  # versions, not results
    return re.sub(r"\]\([^)]*\)", "]", text)


@pytest.mark.parametrize("name", ["README.md", "docs/findings.md"])
def test_every_decimal_of_the_readme_and_the_findings_is_a_quote(name):
    """A number with a decimal point in their prose comes from a report, so it must be a quote."""
    prose = _prose((ROOT / name).read_text(encoding="utf-8"))
    loose = [m.group() for m in re.finditer(r"(?<![\w.])[-+]?\d+\.\d+", prose)]
    # inputs of the studies, not results: the preset's kinematic relation and loads (models/presets.py),
    # its CG height, and the study's bound of the steering relation
    allowed = {"0.6937", "5.8", "7.2", "1.3", "1.0"}
    assert set(loose) <= allowed, f"{name}: unquoted decimals {sorted(set(loose) - allowed)}"


BENCHMARK_MARKS = re.compile(r"\b\d\d:\d\d UTC\b|load average|\bload \d+(\.\d+)?\b")


def test_benchmark_figures_stand_only_in_the_performance_page():
    """Times of day and machine loads belong to measurements, which docs/performance.md holds."""
    hits = []
    for doc in docs.documents():
        if doc.name == "performance.md" or not doc.is_file():
            continue
        for i, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), 1):
            if BENCHMARK_MARKS.search(line):
                hits.append(f"{doc.relative_to(ROOT)}:{i}: {line.strip()[:100]}")
    assert not hits, "\n".join(hits)


RUN = ("python3 -m venv .venv && . .venv/bin/activate && pip install -c constraints.txt -e . && "
       "python -m optim.run studies/heavy_passenger_vehicle.yaml")
TEST = ("python3 -m venv .venv && . .venv/bin/activate && pip install -c constraints.txt -e '.[test]' && "
        "ruff check . && mypy && python -m pytest")


def test_the_readme_gives_the_two_commands_and_ci_runs_the_second():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```sh\n(.*?)\n```", readme, re.S)
    assert blocks[:2] == [RUN, TEST]  # first, in this order, both installing from the lock
    assert TEST in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "bash .ci/run --latest" in readme and "pip freeze" in readme  # newest releases; refreshing the lock
    assert len(readme.splitlines()) <= 300
