"""Cost of an optimum under each wear measure: the physical ones (``friction_work``, ``tread_life``, ...)
against the paper's Eq. 11 index (``total``, ``max_axle``) on the same study and the same NLP structure.

    python benchmarks/wear_measures.py [--repeats R] [--tyres linear|magic_formula]

The study: the main study's preset (heavy_passenger_vehicle_unequal) on a 200 m circle at 20-100 km/h,
three design variables (steer gain of front2, Ld, Lt), the understeer gradient within 25 %. Each
round solves every measure once from the baseline (fresh problems and solvers, so each solve pays
its own setup: graph, nlpsol, IPOPT), in an order that rotates between rounds; the table gives the
median wall time and IPOPT iterations per measure and the median over rounds of each measure's
time over ``max_axle``'s in the same round (the machine's speed drifts between rounds).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from optim.objectives import MEASURES  # noqa: E402
from optim.pipeline import load_study  # noqa: E402
from optim.problem import build_problem  # noqa: E402
from optim.solvers import _ipopt as ipopt  # noqa: E402


def study(measure: str, tyres: str):
    return load_study({
        "study": "wear_measures",
        "vehicle": {"preset": "heavy_passenger_vehicle_unequal", **({"tyre_model": tyres} if tyres != "linear" else {})},
        "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [20, 40, 60, 80, 100]},
        "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]},
                                 {"name": "Ld", "bounds": [1.5, 2.5]}, {"name": "Lt", "bounds": [1.1, 2.0]}],
                   "constraints": [{"metric": "understeer_gradient", "max_rel_change": 0.25}]},
        "objective": {"measure": measure},
    })


def one(measure: str, tyres: str) -> tuple[float, int, bool]:
    start = time.perf_counter()
    res = ipopt.solve(build_problem(study(measure, tyres)))
    return time.perf_counter() - start, res.iterations, res.success


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--tyres", choices=["linear", "magic_formula"], default="linear")
    args = ap.parse_args()
    names = list(MEASURES)
    times = {m: [] for m in names}
    iters = {m: [] for m in names}
    ratios = {m: [] for m in names}
    for r in range(args.repeats):
        order = names[r % len(names):] + names[:r % len(names)]
        this = {}
        for m in order:
            wall, it, ok = one(m, args.tyres)
            if not ok:
                print(f"{m}: IPOPT did not succeed", file=sys.stderr)
            this[m] = wall
            times[m].append(wall)
            iters[m].append(it)
        for m in names:
            ratios[m].append(this[m] / this["max_axle"])
    print(f"tyres {args.tyres}, {args.repeats} rounds")
    print(f"{'measure':<24} {'basis':<14} {'median s':>9} {'iterations':>10} {'/ max_axle':>10}")
    for m in names:
        print(f"{m:<24} {MEASURES[m].BASIS:<14} {statistics.median(times[m]):9.3f} {statistics.median(iters[m]):10.0f} "
              f"{statistics.median(ratios[m]):10.3f}")


if __name__ == "__main__":
    from _record import record

    record("wear_measures", main)  # prints, and writes the figures into docs/performance.md
