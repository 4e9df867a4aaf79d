"""End-to-end wall time of ``python -m optim.run STUDY`` as a subprocess (median of several runs).

    python benchmarks/end_to_end.py [--repeats R] [STUDY ...]

Default: the main study (``studies/heavy_passenger_vehicle.yaml``) and the sweep study
(``studies/heavy_passenger_vehicle_sweep.yaml``). Each run writes into a fresh temporary folder;
the time includes Python start-up and imports, IPOPT, the report, plots and (for the sweep) the
Parquet chunks.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ("studies/heavy_passenger_vehicle.yaml", "studies/heavy_passenger_vehicle_sweep.yaml")


def run_once(study: str) -> float:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "optim.run", study, "--out", out], cwd=ROOT, env=env,
                              capture_output=True, text=True)
        wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"{study}: exit {proc.returncode}: {proc.stderr.strip().splitlines()[-1:]}")
    return wall


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("studies", nargs="*", default=list(DEFAULT))
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    imports = [run_import() for _ in range(args.repeats)]
    print(f"end to end: python -m optim.run STUDY --out TMP, median of {args.repeats} runs, {os.cpu_count()} cores")
    print(f"{'study':48s} {'median [s]':>10s} {'min [s]':>8s} {'max [s]':>8s}")
    label = "(start-up: python -c 'import optim.run, casadi')"
    print(f"{label:48s} {statistics.median(imports):10.3f} "
          f"{min(imports):8.3f} {max(imports):8.3f}")
    for study in args.studies:
        times = [run_once(study) for _ in range(args.repeats)]
        print(f"{study:48s} {statistics.median(times):10.3f} {min(times):8.3f} {max(times):8.3f}")


def run_import() -> float:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import optim.run, casadi"], cwd=ROOT, env=env, check=True)
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
