"""Saturating tyres: steady-state throughput over a batch, and IPOPT's wall time against the linear tyre.

    python benchmarks/saturating_tyres.py [--points N] [--repeats R] [--ipopt-only | --throughput-only]

1. Throughput: design-speed points per second of the Magic Formula steady state (Newton unrolled in
   the casadi graph: ``models.nonlinear``, 19 fixed iterations along the homotopy, with the residual
   as an output so every point is checked), compiled to C by casadi's code generator
   (``optim.sweep._compiled``) and run on 1 and 2 threads; the linear closed form alongside; the fast
   schedule (``models.nonlinear.solve_fast``: 1 Newton step on the tyres' series from the loaded linear
   start, 2 Chebyshev steps on the formula) on casadi's C and on the vectorised batch C
   (``optim.sweep._vector``), each with
   the robust re-solve of its unconverged points, beside the goal (5e6 points/s on 2 cores) and the
   work per point against the machine's peak; then where the vectorised kernel's time goes (its CPU
   time per point whole and without its atan, sin and cos calls, ``time_split``). The
   vehicle is the 8x4 laden truck on the shipped 315/80R22.5 file with load transfer; each point is
   a design (steer gain of axle 2, stiffness scale) and a speed on a 200 m circle. The share of
   points that converged (residual <= 1e-9, on the branch) is printed too.
2. IPOPT: the steer-gain optimum of the same truck on a 200 m circle at 20-100 km/h, with linear
   tyres and with the Magic Formula side by side, on three routes: cold (the first build and solve,
   in a fresh process), the problem built once and solved again, and a new problem of the same
   structure (other numbers) built and solved on the shared nlpsol; wall and CPU time (medians) and
   their ratios beside the goal (at most 3x).

Measured under whatever load the machine has: the script prints ``os.getloadavg()``.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

from models import nonlinear  # noqa: E402
from models.axles import on_tyre_model  # noqa: E402
from models.presets import truck_8x4_laden  # noqa: E402
from models.steady_state import OUTPUTS, model_function, two_track_args  # noqa: E402
from models.vehicle import Vehicle  # noqa: E402
from optim.sweep import _vector  # noqa: E402
from optim.sweep._compiled import CompiledFunction  # noqa: E402
from optim.sweep._vector import BatchFunction  # noqa: E402

RADIUS = 200.0


def point_function(vehicle: Vehicle, schedule: str = "robust") -> ca.Function:
    """(d = [s2, stiffness scale], V) -> [total wear, residual, existence margin, lift margin]."""
    setup = vehicle.tyre_setup()
    p: Any = vehicle.params()  # casadi matrices (its stubs do not index them)
    d, V = ca.SX.sym("d", 2), ca.SX.sym("V")
    steer = ca.vertcat(p.steer[0], d[0], p.steer[2], p.steer[3])
    C = p.cornering_stiffness * d[1]
    res = model_function(setup, "fixed_path", schedule)(p.x, C, steer, p.load, p.mass, p.yaw_inertia, p.reference_load, V, RADIUS, 1.0, 1.0,
                                                         *two_track_args(p, setup))
    out = dict(zip(OUTPUTS, res))
    y = ca.vertcat(ca.sum1(out["wear"]), out["residual"], out["existence_margin"], out["lift_margin"])
    return ca.Function(f"sat_point_{schedule}", [d, V], [y], {"cse": True})


def converged(Y: np.ndarray) -> np.ndarray:
    return (Y[:, 1] <= 1e-9) & (Y[:, 2] > 0) & (Y[:, 3] > 0)


def throughput(vehicle: Vehicle, n: int, repeats: int, threads: int, schedules: tuple = ("robust",),
               vector: bool = False) -> tuple[float, float, np.ndarray, float]:
    """Points/s of the first schedule, re-solving its unconverged points with the next ones (two-pass);
    ``vector``: the first schedule on the vectorised batch C (``optim.sweep._vector``)."""
    fs: list[Callable[..., np.ndarray]] = [CompiledFunction(point_function(vehicle, s)) for s in schedules]
    if vector:
        batch = BatchFunction(point_function(vehicle, schedules[0]))
        fs[0] = lambda D, V, threads=1: batch(D, V, threads=threads)[0]
    rng = np.random.default_rng(1)
    D = np.column_stack([rng.uniform(0.5, 0.9, n), rng.uniform(0.8, 1.2, n)])
    V = rng.uniform(20, 100, n) / 3.6  # up to 3.9 m/s^2 on the 200 m circle
    times, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        Y = fs[0](D, V, threads=threads)
        for f in fs[1:]:
            bad = ~converged(Y)
            if bad.any():
                Y[bad] = f(D[bad], V[bad], threads=threads)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    # points per CPU second: what one dedicated core gives, whatever else the machine runs
    return n / statistics.median(times), converged(Y).mean(), Y, n / statistics.median(cpu)


def bench_study(vehicle, yaw_scale=1.0):
    """The steer-gain optimum of ``vehicle`` on the 200 m circle at 20-100 km/h (total wear)."""
    from dataclasses import replace

    from optim.study import Maneuver, Objective, Study, Variable

    speeds = tuple(v / 3.6 for v in (20, 40, 60, 80, 100))
    return Study(name="bench", description="", vehicle=replace(vehicle, yaw_inertia=yaw_scale * vehicle.yaw_inertia),
                 maneuver=Maneuver("fixed_path", speeds, None, RADIUS),
                 objective=Objective("total", (0, 1, 2, 3), (1.0,) * 5),
                 variables=(Variable("steer", "front2", (0.3, 1.0)),), constraints=())


def vehicle_of(model):
    return on_tyre_model(truck_8x4_laden(), model)


def _cold(model):
    """In this fresh process: build the problem and solve it once (imports done first); print JSON."""
    import json

    from optim.core._optimize import solve_local
    from optim.problem import build_problem

    st = bench_study(vehicle_of(model))
    t0, c0 = time.perf_counter(), time.process_time()
    res = solve_local(build_problem(st))
    print(json.dumps({"wall": time.perf_counter() - t0, "cpu": time.process_time() - c0, "x": res.x[0], "status": res.status}))


def cold_times(models, repeats):
    """Per model, median (wall, CPU) of the first build + solve in a fresh process (no graph, nlpsol or
    tyre function built yet), and the medians of each round's ratios to the first model. The models
    alternate within each round, so a drift of the machine's speed reaches them alike."""
    import json
    import subprocess

    runs = {m: [] for m in models}
    for _ in range(repeats):
        for m in models:
            out = subprocess.run([sys.executable, __file__, "--cold", m], check=True, capture_output=True, text=True, cwd=ROOT)
            runs[m].append(json.loads(out.stdout.strip().splitlines()[-1]))
    first = runs[models[0]]
    return {m: (statistics.median(r["wall"] for r in rs), statistics.median(r["cpu"] for r in rs), rs[-1],
                statistics.median(r["wall"] / f["wall"] for r, f in zip(rs, first)),
                statistics.median(r["cpu"] / f["cpu"] for r, f in zip(rs, first))) for m, rs in runs.items()}


def timed(fn, repeats):
    wall, cpu, out = [], [], None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu), out


def ipopt_routes(model, repeats, cold):
    """(wall, CPU, result) of the three routes of one tyre model (``cold``: its ``cold_times``); see ``main``."""
    from optim.core._optimize import solve_local
    from optim.problem import build_problem

    problem = build_problem(bench_study(vehicle_of(model)))
    solve_local(problem)  # builds the problem's nlpsol
    many = 10 * repeats  # milliseconds each: more of them for a steady median
    again = timed(lambda: solve_local(problem), many)
    scales = iter(np.linspace(0.8, 1.2, many + 1)[1:])  # new numbers each time, one structure
    variant = timed(lambda: solve_local(build_problem(bench_study(vehicle_of(model), next(scales)))), many)
    return {"cold": cold, "again": again, "variant": variant}


GOAL = 3.0  # the saturating optimum at most 3x the linear one's wall time
STEADY_GOAL = 5e6  # Magic Formula steady states per second on 2 cores
# flop/s: 2 cores x 2.25 GHz x 2 FMA pipes (Zen 2 has two 256-bit FMA units) x 4 doubles x 2 flops per FMA;
# the base clock (the guest sees no boost): an upper bound of the double-precision arithmetic
PEAK = 2 * 2.25e9 * 2 * 4 * 2


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--cold":
        _cold(sys.argv[2])
        return
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ipopt-only", action="store_true", help="skip the steady-state throughput")
    ap.add_argument("--throughput-only", action="store_true", help="skip the IPOPT comparison")
    args = ap.parse_args()
    print(f"load average before: {os.getloadavg()}")
    if not args.ipopt_only:
        throughput_table(args)
    if args.throughput_only:
        print(f"load average after: {os.getloadavg()}")
        return
    cold = cold_times(("linear", "magic_formula"), args.repeats)
    routes = {model: ipopt_routes(model, args.repeats, cold[model]) for model in ("linear", "magic_formula")}
    lin, sat = routes["linear"], routes["magic_formula"]
    print()
    print("IPOPT optimum of the steer gain (8x4 truck, 200 m circle, 5 speeds), linear and Magic Formula tyres side "
          f"by side, medians of {args.repeats} (cold) and {10 * args.repeats} (the others):")
    print("- cold: the first build of the problem and its solve in a fresh process (graph, nlpsol, tyre functions built);")
    print("- problem built once, solved again (a multistart, the polish, a second stage on the same study);")
    print("- a new problem of the same structure (the yaw inertia x 0.8-1.2: variants, compare rows): built, "
          "and solved on the shared nlpsol.")
    print()
    print("| route | linear wall [s] | MF wall [s] | ratio, wall | linear CPU [s] | MF CPU [s] | ratio, CPU | goal |")
    print("|---|---|---|---|---|---|---|---|")
    for key, label in (("cold", "cold: build + solve (ratios: medians of the rounds' own)"),
                       ("again", "problem built once, solved again"), ("variant", "new numbers, shared nlpsol: build + solve")):
        a, b = lin[key], sat[key]
        r_wall, r_cpu = (b[3], b[4]) if key == "cold" else (b[0] / a[0], b[1] / a[1])
        print(f"| {label} | {a[0]:.4f} | {b[0]:.4f} | {r_wall:.2f} | {a[1]:.4f} | {b[1]:.4f} | {r_cpu:.2f} | "
              f"<= {GOAL:g}x |")
    x_lin, x_sat = lin["again"][2], sat["again"][2]
    print()
    print(f"optimum s2: linear {x_lin.x[0]:.4f} ({x_lin.status}), Magic Formula {x_sat.x[0]:.4f} ({x_sat.status}); "
          f"cold runs gave {lin['cold'][2]['x']:.4f} and {sat['cold'][2]['x']:.4f}")
    print(f"load average after: {os.getloadavg()}")


FAST = " + ".join([f"{nonlinear.SERIES_STEPS} series"] + [f"{nonlinear.FAST_STEPS.count(k)} {k.capitalize()}"
                   for k in dict.fromkeys(nonlinear.FAST_STEPS)]) + " steps"  # the fast schedule's steps (solve_fast)


def operation_counts(f: ca.Function) -> dict[str, int]:
    """How many of ``f``'s operations are atan, sin, cos and divisions (the costly ones)."""
    ops = [f.instruction_id(k) for k in range(f.n_instructions())]
    return {name: ops.count(op) for name, op in (("atan", ca.OP_ATAN), ("sin", ca.OP_SIN), ("cos", ca.OP_COS),
                                                  ("divisions", ca.OP_DIV))}


def operations(f: ca.Function) -> int:
    """casadi's operation count of ``f``: its instructions but the inputs, outputs and constants (each
    at most one floating-point operation; a sin or atan counts as one)."""
    skip = (ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST)
    return sum(f.instruction_id(k) not in skip for k in range(f.n_instructions()))


@contextmanager
def without_calls(names: tuple[str, ...]):
    """Batch C written with libmvec's ``names`` (atan, sin, cos) replaced by their argument: a kernel that
    does all of the work per point but those calls (its values are no steady states), to time them apart."""
    plain = _vector.batch_source

    def stripped(f: ca.Function, vector: bool, width: int | None = None) -> str:
        src = plain(f, vector, width)
        mvec = _vector.ISAS[_vector.resolved_width(width)].mvec
        for name in names:
            src = src.replace(f"= {mvec}v_{name}(", "= (")
        return src
    _vector.batch_source = stripped
    try:
        yield
    finally:
        _vector.batch_source = plain


def time_split(f: ca.Function, n: int, repeats: int) -> list[tuple[str, float]]:
    """CPU seconds per point of the vectorised kernel of ``f`` on 1 thread, whole and without its
    transcendental calls (``without_calls``); the kernels interleaved, medians of ``repeats`` rounds."""
    variants = {"whole kernel": (), "without atan": ("atan",), "without sin, cos": ("sin", "cos"),
                "without atan, sin, cos": ("atan", "sin", "cos")}
    kernels = {}
    for label, names in variants.items():
        with without_calls(names):
            kernels[label] = BatchFunction(f)
    rng = np.random.default_rng(2)
    D = np.column_stack([rng.uniform(0.5, 0.9, n), rng.uniform(0.8, 1.2, n)])
    V = rng.uniform(20, 100, n) / 3.6
    cpu: dict[str, list[float]] = {label: [] for label in kernels}
    for _ in range(repeats):
        for label, kernel in kernels.items():
            c0 = time.process_time()
            kernel(D, V)
            cpu[label].append((time.process_time() - c0) / n)
    return [(label, statistics.median(v)) for label, v in cpu.items()]


def throughput_table(args: argparse.Namespace) -> None:
    sat = on_tyre_model(truck_8x4_laden(), "magic_formula")
    lin = on_tyre_model(truck_8x4_laden(), "linear")
    print("| steady states (8x4 truck, 200 m circle) | threads | points/s (wall) | points per CPU second | converged | goal |")
    print("|---|---|---|---|---|---|")
    ref, vec2 = None, 0.0
    for label, veh, schedules, vector in (
            ("linear (closed form)", lin, ("robust",), False),
            ("Magic Formula, robust schedule (19 Newton steps)", sat, ("robust",), False),
            (f"Magic Formula, fast ({FAST}) + robust re-solve of unconverged points", sat, ("fast", "robust"), False),
            (f"Magic Formula, fast ({FAST}) on the vectorised batch C ({_vector.vector_width()} points per instruction) "
             "+ robust re-solve",
             sat, ("fast", "robust"), True)):
        for threads in (1, 2):
            rate, ok, Y, per_cpu = throughput(veh, args.points, args.repeats, threads, schedules, vector)
            goal = ""
            if veh is sat and schedules[0] == "fast" and threads == 2 and vector:  # the engine's route (the others: for comparison)
                goal = f">= {STEADY_GOAL:.0e} points/s: {rate / STEADY_GOAL:.2f}x"
                vec2 = rate
            print(f"| {label} | {threads} | {rate:.3g} | {per_cpu:.3g} | {100 * ok:.2f} % | {goal} |")
            if veh is sat:
                if ref is None:
                    ref = Y
                else:  # every route finds the same steady states
                    assert np.allclose(Y[:, 0], ref[:, 0], rtol=1e-9), "fast and robust schedules disagree"
    fast = point_function(sat, "fast")
    ops, counts = operations(fast), operation_counts(fast)
    kept = sum("/" in line for line in _vector.loop_body(fast, vector=True)[0])
    print()
    print(f"Work per point of the fast schedule: {ops} operations of casadi's graph ({', '.join(f'{v} {k}' for k, v in counts.items())}; "
          f"8 tyres: {FAST}, the final residual and Jacobian (existence margin), lift margin and wear). By hand, "
          "one Magic Formula force with its slope at a known load is about 31 operations (2 atan, 1 sin, 1 cos, "
          "2 divisions), its second derivative (a Chebyshev step) from the same functions; a series step is rational; "
          "the load terms (Ky's sin(2 atan u) written as 2u/(1+u^2)) about 20 more per tyre and speed. At the vectorised "
          f"rate on 2 threads that is {vec2 * ops / 1e9:.2f} Gop/s, {vec2 * ops / PEAK:.1%} of the machine's "
          f"{PEAK / 1e9:.0f} Gflop/s (2 cores x 2.25 GHz x 2 FMA pipes x 4 doubles x 2 flops), counting each "
          "operation as one flop (an atan or sin is in fact tens). The vectorised C writes the divisions by a "
          f"constant or by a shared divisor as products by its reciprocal: {kept} of the {counts['divisions']} "
          "divisions are left.")
    if vec2:
        split = time_split(fast, min(args.points, 400_000), max(args.repeats, 5))
        whole = split[0][1]
        print()
        print("Where the time of the vectorised kernel goes (CPU time per point on 1 thread, the kernels interleaved, "
              "medians; a kernel without a function's calls does all the rest of the work):")
        print()
        print("| kernel | CPU ns per point | share of the whole kernel | cycles per point at 2.25 GHz |")
        print("|---|---|---|---|")
        for label, t in split:
            print(f"| {label} | {t * 1e9:.0f} | {t / whole:.0%} | {t * 2.25e9:.0f} |")
        rest, other = split[-1][1], ops - counts["atan"] - counts["sin"] - counts["cos"]
        t_atan, t_trig = whole - split[1][1], whole - split[2][1]
        print()
        w = _vector.vector_width()  # points per call and per instruction
        print(f"The {counts['atan']} atan calls take {t_atan / whole:.0%} of the kernel "
              f"({w * t_atan * 2.25e9 / counts['atan']:.0f} cycles per {w}-wide call), the {counts['sin']} sin and "
              f"{counts['cos']} cos calls {t_trig / whole:.0%} "
              f"({w * t_trig * 2.25e9 / (counts['sin'] + counts['cos']):.0f} cycles per call); the {other} other "
              f"operations {rest / whole:.0%}, {other / (w * rest * 2.25e9):.1f} {w}-wide instructions per cycle.")


if __name__ == "__main__":
    if "--cold" in sys.argv:  # a child of cold_times: prints its JSON only, never the page's block
        main()
    else:
        from _record import record

        record("saturating_tyres", main)  # prints, and writes the figures into docs/performance.md
