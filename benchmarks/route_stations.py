"""Route evaluation: 1e5 stations for one design, vectorised against a per-station Python loop.

    python benchmarks/route_stations.py [--stations N] [--repeats R]

Vectorised: ``models.route.route_function`` (one casadi Function of all stations,
MX vector operations on 1 x N rows). Loop: the same physics one station at a
time (``stations_function(n_axles, 1)`` called from Python per station), on a
1e4-station slice, its time scaled to N stations (a full loop takes minutes).
Both give the same totals (checked). Also timed: the same route with saturating
(Magic Formula) tyres, Newton per station. Medians of R runs; prints the machine load.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

from models.presets import heavy_passenger_vehicle  # noqa: E402
from models.route import param_args, route_function, stations_function  # noqa: E402

GOAL_MS = 50.0  # a 1e5-station route for one design, linear tyres, on 2 cores


def median(fn, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--stations", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args(argv)
    n = args.stations
    veh = heavy_passenger_vehicle()
    rng = np.random.default_rng(0)
    k = np.convolve(np.where(rng.random(n) < 0.02, rng.normal(0, 0.05, n), 0.0), np.ones(15) / 15, "same")
    v = np.minimum(80 / 3.6, np.sqrt(2.0 / np.maximum(np.abs(k), 1e-9)))
    a = np.gradient(v**2, 2.0) / 2
    ds = np.full(n, 2.0)
    p = param_args(veh.params(), ca.DM([7e5, 7e5, 1.1e6, 1.1e6]), ca.DM([0, 0, 0.5, 0.5]), ca.DM([0.25] * 4), 0.006)
    f = route_function(veh.n_axles, n)
    flat = np.zeros_like(k)  # crossfall and grade
    rows = [r[None, :] for r in (k, v, a, flat, flat, ds)]
    f(*p, *rows)  # first call: casadi's setup
    t_vec, out = median(lambda: f(*p, *rows), args.repeats)
    wear_vec = np.array(out[2]).ravel()

    m = min(n, 10_000)
    one = stations_function(veh.n_axles, 1)

    def loop():
        wear = np.zeros(veh.n_axles)
        for i in range(m):
            res = one(*p, k[i], v[i], a[i], 0.0, 0.0)
            wear += np.array(res[7]).ravel() * ds[i]
        return wear

    t_loop_m, wear_loop = median(loop, max(1, args.repeats // 3))
    check = np.array(route_function(veh.n_axles, m)(*p, *[r[:, :m] for r in rows])[2]).ravel()
    assert np.allclose(wear_loop, check, rtol=1e-10), (wear_loop, check)
    t_loop = t_loop_m * n / m
    load = os.getloadavg()
    print(f"Route of {n} stations, one design ({veh.n_axles} axles), small-angle single track; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
          f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores; Eq. 11 wear over the route "
          f"{wear_vec.round(1).tolist()} N m, the loop's slice the same to 1e-10")
    print()
    print("| what | goal | measured |")
    print("|---|---|---|")
    print(f"| a {n}-station route for one design, linear tyres, vectorised (casadi MX rows, median of {args.repeats}) "
          f"| <= {GOAL_MS:g} ms | {t_vec * 1e3:.1f} ms ({t_vec * 1e3 / GOAL_MS:.2f}x the goal): {t_loop / t_vec:.0f}x a "
          f"per-station Python loop ({t_loop * 1e3:.0f} ms, measured on {m} stations and scaled) |")
    # kind route (linear tyres): the route's moments once, then the wear of its equivalent stations
    from models.route import equivalent_stations
    from models.steady_state import evaluate

    t_eq, nodes = median(lambda: equivalent_stations(k, v, ds / ds.sum()), args.repeats)
    speeds, kappas, weights = nodes
    graph = evaluate(veh.params(), "route", ca.DM(kappas).T, speeds)  # noqa: F841 - warm the model function
    t_node, out_node = median(lambda: evaluate(veh.params(), "route", ca.DM(kappas).T, speeds), args.repeats)
    wear_eq = np.array(out_node["wear"]) @ np.array(weights) * ds.sum()
    assert np.allclose(wear_eq, wear_vec, rtol=1e-9), (wear_eq, wear_vec)
    print(f"| under kind route: the route's equivalent stations | - | {t_eq * 1e3:.1f} ms once, then {t_node * 1e3:.2f} ms "
          f"per design ({len(speeds)} stations; the same Eq. 11 wear to 1e-9) |")
    # the same route with saturating tyres (Magic Formula truck tyres): Newton per station, mapped
    sys.path.insert(0, str(ROOT / "tests" / "models"))
    from test_route import on_truck_tyres  # noqa: E402 - the tests' truck-tyre vehicle

    mf = on_truck_tyres(veh)
    fs = route_function(veh.n_axles, n, mf.tyre_setup())
    pm = param_args(mf.params(), ca.DM([7e5, 7e5, 1.1e6, 1.1e6]), ca.DM([0, 0, 0.5, 0.5]), ca.DM([0.25] * 4), 0.006)
    fs(*pm, *rows)
    t_sat, out_sat = median(lambda: fs(*pm, *rows), max(1, args.repeats // 2))
    print(f"| the same route on Magic Formula tyres (Newton per station, casadi map; compiled: benchmarks/route_newton.py) "
          f"| - | {t_sat * 1e3:.0f} ms, largest station residual {float(out_sat[3]):.1e} (relative to M g) |")


if __name__ == "__main__":
    from _record import record

    record("route_stations", main)  # prints, and writes the figures into docs/performance.md
