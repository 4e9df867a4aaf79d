"""Routes on Magic Formula tyres and the exact kinematics: all stations at once against one at a time.

    python benchmarks/route_newton.py [--stations N] [--repeats R]

A route of N stations (the random bends of ``benchmarks/route_stations.py``, up to
3.5 m/s^2, with straights between them) driven by the seed's heavy passenger vehicle
on the Magic Formula truck tyres, on the exact single-track kinematics and on the
two-track model, and on its linear tyres on the two-track model. Only the stations in
a bend are Newton-solved (a flat straight's steady state is zero slip); their share is
printed.

- at speed: ``optim.routes._newton.station_values``, the fixed-step Newton solve
  of ``models._route_newton`` over all stations, compiled with the stations' loop
  innermost (``optim.sweep._vector``: eight stations per instruction on AVX-512, four on AVX2), each
  station checked, the homotopy where it fails; on both cores and on one;
- the route evaluation before: five Newton steps per station, casadi's jit, one
  station per call through casadi's map, one thread;
- per-station loop: the robust homotopy station (``models.route.stations_function``
  with one station) called from Python station by station, on a slice of the
  route, its time scaled to N stations;
- mapped homotopy: the same homotopy mapped over the stations in casadi's
  virtual machine (the route evaluation before), on a slice, scaled.

The rounds are interleaved (each round times every method once); medians of R
rounds. Every station's values are checked against the homotopy's (to 1e-9).
Also: the duty cycle's derivatives (gradient and Hessian of the route's wear in a
steer gain) through the unrolled homotopy, through casadi's ``rootfinder`` (the
implicit function theorem) and through the two Newton steps of
``models._route_newton.polish_function``, on a short route.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TypeVar

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

from models.axles import TyreSetup  # noqa: E402
from models.presets import heavy_passenger_vehicle  # noqa: E402
from models.route import param_args, stations_function  # noqa: E402
from models.tyres import MagicFormula, parse  # noqa: E402
from models.vehicle import Vehicle  # noqa: E402
from optim.routes import _newton as newton  # noqa: E402

T = TypeVar("T")
GOAL_S = 0.200  # 1e5 stations with Magic Formula tyres and the exact kinematics on 2 cores
GOAL_STATIONS = 100_000


def on_truck_tyres(vehicle: Vehicle) -> Vehicle:
    tyre = MagicFormula(parse((ROOT / "models" / "tyres" / "data" / "truck_315_80R22_5.tir").read_text()))
    axles = [replace(a, tyre=tyre, tyres=2 if a.steer else 4,
                     cornering_stiffness=(2 if a.steer else 4) * float(tyre.cornering_stiffness(a.load / (2 if a.steer else 4))))
             for a in vehicle.axles]
    return replace(vehicle, axles=tuple(axles))


def two_track(vehicle: Vehicle) -> Vehicle:
    return replace(vehicle, kinematics="exact", model="two_track", axles=tuple(replace(a, track_width=2.0) for a in vehicle.axles))


def vehicles() -> dict[str, Vehicle]:
    mf = on_truck_tyres(heavy_passenger_vehicle())
    return {"Magic Formula, exact single track": replace(mf, kinematics="exact"), "Magic Formula, two track": two_track(mf),
            "linear tyres, two track": two_track(heavy_passenger_vehicle())}


GOALS_S = {"linear tyres, two track": 0.100}  # the others: GOAL_S


def route(n: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    k = np.convolve(np.where(rng.random(n) < 0.02, rng.normal(0, 0.05, n), 0.0), np.ones(15) / 15, "same")
    v = np.minimum(80 / 3.6, np.sqrt(3.5 / np.maximum(np.abs(k), 1e-9)))
    a = np.gradient(v**2, 2.0) / 2
    flat = np.zeros(n)
    return [r[None, :] for r in (k, v, a, flat, flat)]


def args_of(vehicle: Vehicle) -> list:
    loads = np.array([a.load for a in vehicle.axles])
    return param_args(vehicle.params(), ca.DM(17.7 * loads), ca.DM([0, 0, 0.5, 0.5]), ca.DM(loads / loads.sum()), 0.006)


def scalar_limit(cores: int) -> float:
    """One scalar operation per cycle on each of ``cores`` at the CPU's clock (/proc/cpuinfo), or 0 if unknown."""
    try:
        mhz = [float(line.split(":")[1]) for line in Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("cpu MHz")]
    except OSError:
        return 0.0
    return cores * max(mhz) * 1e6 if mhz else 0.0


def timed(fn: Callable[[], T]) -> tuple[float, T]:
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def old_path(setup: TyreSetup, n_axles: int) -> tuple[ca.Function, Callable]:
    """The route evaluation before the vectorised stations: five Newton steps from the linear start (the 2 x 2
    systems by casadi's solve, det J at the solution evaluated apart), compiled by casadi's jit (gcc -O1), on
    casadi's serial map into numpy buffers, one thread; straights by casadi's virtual machine; the check."""
    from models.route import PARAM_INPUTS, newton_station_function

    f = newton_station_function(setup, (1.0,), (5,), name="route_station_newton_5_old", checks=True)
    with tempfile.TemporaryDirectory() as folder:
        opts: dict = {"jit": True, "compiler": "shell", "jit_name": "route_newton", "jit_cleanup": False,
                      "jit_options": {"flags": ["-O1"], "directory": folder + "/", "cleanup": False, "verbose": False}}
        sym = f.sx_in()
        jit = ca.Function(f"{f.name()}_c", sym, f.call(sym), f.name_in(), f.name_out(), opts)
    maps = {}

    def values(args: list, rows: list[np.ndarray]) -> tuple[dict, np.ndarray]:
        bent = np.flatnonzero((rows[0][0] != 0) | (rows[3][0] != 0))
        n = rows[0].shape[1]
        if bent.size not in maps:
            maps[bent.size] = jit.map(f"old_{bent.size}", "serial", int(bent.size), list(range(len(PARAM_INPUTS))), [])
        params = [np.array(a, float) for a in args]
        out = newton.evaluate(newton.route_newton.straight_function(n_axles, n), params + rows)
        solved = newton.evaluate(maps[bent.size], params + [r[:, bent] for r in rows])
        fast = newton.route_newton.converged(solved.pop("residual").ravel(), solved.pop("branch").ravel(),
                                             solved.pop("step").ravel())
        for k, v in solved.items():
            out.setdefault(k, np.zeros((v.shape[0], n)))[:, bent] = v
        return out, fast
    return jit, values


def stations(name: str, vehicle: Vehicle, n: int, repeats: int) -> None:
    setup, n_ax = vehicle.tyre_setup(), vehicle.n_axles
    args, rows = args_of(vehicle), route(n)
    first = newton.route_newton.first_steps(setup)
    assert isinstance(first, tuple)
    t_compile, _ = timed(lambda: newton.compile_stations(setup, n_ax))
    t_old_compile, (old_jit, old) = timed(lambda: old_path(setup, n_ax))
    m_loop, m_map = min(n, 1000), min(n, 10_000)
    one = stations_function(n_ax, 1, setup)
    mapped = stations_function(n_ax, m_map, setup)

    def loop() -> np.ndarray:
        return np.hstack([np.array(one(*args, *[r[0, i] for r in rows])[3]) for i in range(m_loop)])

    fast = lambda threads: newton.station_values(setup, n_ax, args, rows, compiled=True, threads=threads)  # noqa: E731
    fast(1), fast(2), old(args, rows)  # the maps' and buffers' setup
    times: dict[str, list[float]] = {"threads": [], "serial": [], "old": [], "loop": [], "map": []}
    for _ in range(repeats):  # interleaved rounds
        t, out = timed(lambda: fast(2))
        times["threads"].append(t)
        times["serial"].append(timed(lambda: fast(1))[0])
        t, (old_out, old_fast) = timed(lambda: old(args, rows))
        times["old"].append(t)
        times["loop"].append(timed(loop)[0] * n / m_loop)
        t, ref = timed(lambda: mapped(*args, *[r[:, :m_map] for r in rows]))
        times["map"].append(t * n / m_map)
    ref = dict(zip(mapped.name_out(), ref))
    for key in ("steer", "slip_angles", "wear", "longitudinal_work"):
        want = np.array(ref[key])
        np.testing.assert_allclose(out[key][:, :m_map], want, rtol=1e-9, atol=1e-12 * np.abs(want).max())
        np.testing.assert_allclose(old_out[key], out[key], rtol=1e-9, atol=1e-12 * np.abs(want).max())
    med = {k: statistics.median(v) for k, v in times.items()}
    fell_back = int((~out["fast"]).sum())
    goal_s = GOALS_S.get(name, GOAL_S)
    goal = f"<= {goal_s * 1e3:.0f} ms for {GOAL_STATIONS:.0e} stations"
    best = min(("threads", "serial"), key=lambda k: med[k])
    other = "threads" if best == "serial" else "serial"
    width = newton.compiled_station_function(setup, first).width
    how = {"threads": f"{newton.THREADS} threads", "serial": "1 thread"}
    scaled = med[best] * GOAL_STATIONS / n
    bent = int(((rows[0] != 0) | (rows[3] != 0)).sum())
    print(f"| {name}, {n} stations at speed, {bent} of them in bends and Newton-solved (compiled, "
          f"{width} stations per instruction, {how[best]}; median of {repeats}) | {goal} | "
          f"{med[best] * 1e3:.0f} ms ({scaled * 1e3:.0f} ms per 1e5; {scaled / goal_s:.2f}x the goal; "
          f"{bent / med[best]:.3g} Newton-solved stations/s); {med['old'] / med[best]:.1f}x the route evaluation "
          f"before, {med['loop'] / med[best]:.0f}x the per-station loop, {med['map'] / med[best]:.1f}x the mapped homotopy |")
    print(f"| the same, {how[other]} | - | {med[other] * 1e3:.0f} ms; {med['old'] / med[other]:.1f}x the route "
          f"evaluation before |")
    print(f"| the route evaluation before (5 Newton steps, casadi's jit, 1 station per call, 1 thread; "
          f"{int((~old_fast).sum())} stations fail its check) | - | {med['old'] * 1e3:.0f} ms |")
    print(f"| per-station loop / mapped homotopy (scaled from {m_loop} / {m_map} stations) | - | "
          f"{med['loop']:.1f} s / {med['map']:.2f} s |")
    print(f"| compiling the stations (once per tyre setup) | - | {t_compile:.2f} s (before: {t_old_compile:.2f} s); "
          f"{fell_back} of {n} stations fell back to the homotopy; values equal the homotopy's to 1e-9 |")
    f = newton.route_newton.station_function(setup, first)
    ops = f.n_instructions()
    rate = ops * bent / med[best]
    cores = newton.THREADS if best == "threads" else 1
    limit = scalar_limit(cores)
    print(f"| work per Newton-solved station | - | {ops} operations of casadi's graph ({first[0]} Newton steps and "
          f"{first[1]} chord step; before: {old_jit.n_instructions()}; scalar, each at most one floating-point "
          f"operation): {rate / 1e9:.2f} Gop/s" + (f", {rate / limit:.1%} of one operation per cycle on {cores} core(s) "
                                                   f"at {limit / cores / 1e9:.2f} GHz, {rate / limit / width:.1%} of "
                                                   f"{width} |"
                                                   if limit else " |"))


def derivatives(vehicle: Vehicle, n: int, repeats: int) -> None:
    """Gradient and Hessian of a route's wear in front2's steer gain: three graphs of the same solve."""
    from models import _route_newton as route_newton
    from models.route import PARAM_INPUTS, VEHICLE_INPUTS, _curvature_residual, route_function
    from models.vehicle import VehicleParams

    setup, n_ax = vehicle.tyre_setup(), vehicle.n_axles
    k = np.linspace(1 / 200, 1 / 15, n) * np.where(np.arange(n) % 2, 1, -1)  # bends both ways, up to 2.5 m/s^2
    v = np.sqrt(2.5 / np.abs(k))
    zero = np.zeros(n)
    rows = [ca.DM(r[None, :]) for r in (k, v, zero, zero, zero, np.full(n, 2.0))]
    d = ca.MX.sym("d")
    args = args_of(vehicle)
    s = args[PARAM_INPUTS.index("steer")]
    args[PARAM_INPUTS.index("steer")] = ca.vertcat(s[0], d, s[2], s[3])

    def graph(totals: list) -> ca.Function:
        w = ca.sum1(totals[2])
        return ca.Function("g", [d], [w, ca.gradient(w, d), ca.hessian(w, d)[0]])

    unrolled = graph(route_function(n_ax, n, setup)(*args, *rows))
    solved = newton.route_function(setup, n_ax, n, "hessian")  # held: it keeps its station solve alive
    polished = graph(solved(*args, *rows))
    # casadi's rootfinder per station (Newton, IFT derivatives), started from the linear state
    f = route_newton.station_function(setup)
    z = ca.SX.sym("z", 2)
    sym = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    named = dict(zip(f.name_in(), sym))
    p = VehicleParams(**{k: named["steer_gain" if k == "steer" else k] for k in VEHICLE_INPUTS})
    r = _curvature_residual(p, setup, z, named["curvature"], named["speed"], named["drive_split"], named["crossfall"])[0]
    residual_z = ca.Function("r", [z, ca.vertcat(*[ca.vec(v) for v in sym])], [r])
    rf = ca.rootfinder("rf", "newton", residual_z, {"abstol": 1e-14, "error_on_fail": False})
    wear_of = ca.Function("w", [z, ca.vertcat(*[ca.vec(v) for v in sym])],
                          [ca.sum1(route_newton.polish_function(setup, 0)(*sym, z, 0)[7])])
    P = ca.MX.sym("P", residual_z.sparsity_in(1))
    Z = ca.MX.sym("Z", 2)
    one = ca.Function("one", [Z, P], [wear_of(rf(Z, P), P)])
    inputs = [ca.vec(ca.MX(a)) if not isinstance(a, ca.MX) else ca.vec(a) for a in args]
    p_cols = [ca.vertcat(*inputs, *[r[0, i] for r in rows[:5]]) for i in range(n)]
    start = newton.station_values(setup, n_ax, args_of(vehicle), [np.array(r) for r in rows[:5]])
    z0 = [ca.DM([start["beta"][0, i], start["steer"][0, i]]) for i in range(n)]  # the solution at the baseline
    wear_rf = sum(one(z0[i], p_cols[i]) * 2.0 for i in range(n))
    root = ca.Function("g", [d], [wear_rf, ca.gradient(wear_rf, d), ca.hessian(wear_rf, d)[0]])
    results: dict[str, list] = {}
    graphs = (("unrolled homotopy", unrolled), ("rootfinder (IFT)", root), ("two Newton steps", polished))
    for _, g in graphs:
        g(0.69)  # casadi's setup of the graph, not timed
    for _ in range(repeats):
        for label, g in graphs:
            t, got = timed(lambda: g.call([0.7]))
            results.setdefault(label, []).append((t, [float(x) for x in got]))
    ref = results["unrolled homotopy"][0][1]
    base = statistics.median(t for t, _ in results["unrolled homotopy"])
    for label, runs in results.items():
        t = statistics.median(x for x, _ in runs)
        err = max(abs(a - b) / abs(b) for a, b in zip(runs[0][1], ref))
        print(f"| duty-cycle derivatives, {n} stations: value, gradient and Hessian by the {label} (median of {repeats}) | - | "
              f"{t * 1e3:.0f} ms ({base / t:.1f}x faster than the unrolled homotopy); largest relative difference {err:.1e} |")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--stations", type=int, default=GOAL_STATIONS)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--derivative-stations", type=int, default=200)
    a = ap.parse_args(argv)
    load = os.getloadavg()
    print(f"Load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores.\n")
    print("| what | goal | measured |")
    print("|---|---|---|")
    for name, vehicle in vehicles().items():
        stations(name, vehicle, a.stations, a.repeats)
    derivatives(vehicles()["Magic Formula, exact single track"], a.derivative_stations, a.repeats)


if __name__ == "__main__":
    from _record import record

    record("route_newton", main)  # prints, and writes the figures into docs/performance.md
