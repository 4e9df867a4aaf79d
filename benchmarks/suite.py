"""The test suite's wall time against its goal: at most 90 s on 2 cores.

    python benchmarks/suite.py [--repeats R]

Runs the README's test step (``python -m pytest``, two xdist workers as pyproject.toml sets) R
times in pairs: a first run as on a fresh machine (an empty per-user cache folder,
``XDG_CACHE_HOME``: no compiled model in ``tyrewear/compiled`` and no matplotlib font list), then a
second run on the caches the first left. It gives the median wall time of each, the CPU time of the
test processes, the ratio to the goal, and where the time goes: the modules with the largest summed
test durations (setup, call and teardown, from pytest's JUnit XML) of the last run. No test measures
time; this is where the suite's speed is recorded. One test is left out: the check that every benchmark's block of
docs/performance.md holds a measurement, which this block cannot pass before its first recording.
"""
from __future__ import annotations

import argparse
import collections
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GOAL_S = 90.0
SELF_CHECK = "tests/test_repo.py::test_every_benchmark_records_into_its_block_of_the_performance_page"
SHOWN = 12  # slowest modules listed


def one_run(xml: Path, cache: Path) -> tuple[float, float, str]:
    """Wall and CPU seconds of one whole suite run with the per-user caches in ``cache``, and pytest's summary line."""
    env = {**os.environ, "XDG_CACHE_HOME": str(cache)}
    env.pop("TYREWEAR_CACHE", None)  # the compiled models' folder is then cache/tyrewear/compiled
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"--junitxml={xml}",
                           f"--deselect={SELF_CHECK}"],
                          cwd=ROOT, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    lines = [ln for ln in proc.stdout.splitlines() if re.search(r"\d+ (passed|failed)", ln)]
    summary = lines[-1].strip("= ") if lines else f"exit {proc.returncode}"
    if proc.returncode != 0:
        raise SystemExit(f"the suite failed ({summary}); a red suite has no speed to record")
    return wall, cpu, summary


def by_module(xml: Path) -> tuple[float, list[tuple[str, float]]]:
    sums: collections.Counter = collections.Counter()
    for case in ET.parse(xml).iter("testcase"):
        sums[case.get("classname", "?")] += float(case.get("time", 0.0))
    return sum(sums.values()), sums.most_common(SHOWN)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args(argv)
    walls: dict = {"first": [], "again": []}
    cpus: dict = {"first": [], "again": []}
    with tempfile.TemporaryDirectory() as folder:
        xml = Path(folder) / "suite.xml"
        for r in range(args.repeats):
            cache = Path(folder) / f"cache-{r}"  # empty: the first run is a fresh machine's
            for which in ("first", "again"):
                wall, cpu, summary = one_run(xml, cache)
                walls[which].append(wall)
                cpus[which].append(cpu)
                if which == "first":  # what the first run compiled (optim.sweep._compiled.cache_folder)
                    libraries = len(list((cache / "tyrewear" / "compiled").glob("*.so")))
        total, slowest = by_module(xml)
    print("| what | goal | measured |\n|---|---|---|")
    for which, what in (("first", "first run, empty caches (a fresh machine)"), ("again", "run again, caches kept")):
        wall = statistics.median(walls[which])
        print(f"| `python -m pytest` wall time, {what} (median of {args.repeats}) | <= {GOAL_S:.0f} s on 2 cores | "
              f"{wall:.1f} s ({wall / GOAL_S:.2f}x the goal); CPU {statistics.median(cpus[which]):.0f} s; each run: "
              + ", ".join(f"{w:.1f}" for w in walls[which]) + " s |")
    print(f"| models the first run compiled with the C compiler (last pair) | - | {libraries} libraries |")
    print(f"| last run | - | {summary}; the test durations sum to {total:.0f} s |\n")
    print("| module (last run) | summed durations [s] |\n|---|---|")
    for name, seconds in slowest:
        print(f"| `{name}` | {seconds:.1f} |")


if __name__ == "__main__":
    from _record import record

    record("suite", main)  # prints, and writes the figures into docs/performance.md
