"""Sweep throughput: design-speed points per second of every route, the stored sweep against the
disk's own bandwidth, and the reduced sweep of 1e9 points (one command, prints Markdown tables).

    python benchmarks/sweep_throughput.py [--designs N] [--repeats R] [--reduced-points P]

Every route evaluates the same casadi graph (``optim.sweep._model.design_function``, built from
``optim.core._design.design_params`` and ``models.steady_state``) of the 4-axle study
``studies/heavy_passenger_vehicle_sweep.yaml`` (4 design variables, 5 speeds, fixed path):

- per-point loop: a Python loop calling a casadi Function of (design, speed) once per point;
- per-design loop: a Python loop calling the design Function (all speeds at once) per design;
- casadi map: ``Function.map(N)`` (casadi's virtual machine), serial and with 2 threads;
- compiled C: casadi's C code generation compiled with the system compiler, 1 and 2 threads;
- sweep rows: the compiled route plus the Arrow columns (``optim.sweep._runner.chunk_tables``);
- stored sweeps: ``run_sweep`` on the local process pool writing Parquet chunks (one fsync each) to
  the project's disk, in four formats, with the bytes per row and the disk's ``dd`` figure
  (``--stored-designs``, default 1e6 designs = 5e6 rows: a sustained write of about the size of
  dd's, not the pool's start-up);
  goal: half the disk's write bandwidth or 1e7 rows/s, whichever is fewer rows/s;
- reduced sweep: ``optim.sweep._reduce.run_reduced`` of ``--reduced-points`` design-speed points
  (default 1e9) on the process pool, no rows on disk, in a child process (its memory is its own); goal:
  2e7 points/s on 2 cores, bounded memory; printed beside its share of the compiled evaluator's own
  rate on 2 threads in the same run (what the sweep machinery costs, whatever the machine's load);
- reduced sweep on Magic Formula tyres: the same of ``--mf-points`` points (default 2e7) of
  ``studies/heavy_passenger_vehicle_sweep_mf.yaml``; goal: 5e6 points/s on 2 cores.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

from models.steady_state import outputs  # noqa: E402
from optim.core._design import design_params  # noqa: E402
from optim.pipeline import load_study  # noqa: E402
from optim.sweep._compiled import CompiledFunction  # noqa: E402
from optim.sweep._model import SweepModel, _MapEvaluator  # noqa: E402
from optim.sweep._reduce import run_reduced  # noqa: E402
from optim.sweep._runner import chunk_tables, run_sweep  # noqa: E402
from optim.sweep._sampling import samples  # noqa: E402

STUDY = ROOT / "studies" / "heavy_passenger_vehicle_sweep.yaml"
MF_STUDY = ROOT / "studies" / "heavy_passenger_vehicle_sweep_mf.yaml"  # the same vehicle on Magic Formula tyres
MF_GOAL = 5e6  # reduced-sweep points/s on 2 cores with Magic Formula tyres


def point_function(study) -> ca.Function:
    """(d, speed, radius) -> the per-point outputs (wear per axle, steer, stability margin)."""
    d = ca.SX.sym("d", len(study.variables))
    v, r = ca.SX.sym("v"), ca.SX.sym("r")
    p = design_params(study.vehicle, study.variables, d)
    m = study.maneuver
    out = outputs(p, m.kind, r, v, m.abrasion, m.distance)
    return ca.Function("point", [d, v, r], [ca.vertcat(out["wear"], out["steer"], out["stability_margin"])])


def median_time(fn, repeats, clock=time.perf_counter):
    times = []
    for _ in range(repeats):
        t = clock()
        fn()
        times.append(clock() - t)
    return statistics.median(times)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=200_000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--loop-points", type=int, default=3000)
    ap.add_argument("--reduced-points", type=int, default=1_000_000_000, help="design-speed points of the reduced sweep")
    ap.add_argument("--no-stored", action="store_true", help="skip the stored sweeps (and dd)")
    ap.add_argument("--stored-designs", type=int, default=1_000_000,
                    help="designs of each stored sweep (x 5 speeds: rows); about dd's 512 MiB in the default format")
    ap.add_argument("--mf-points", type=int, default=20_000_000,
                    help="design-speed points of the reduced sweep on Magic Formula tyres (0: skip it)")
    ap.add_argument("--linear-points", type=int, default=100_000_000,
                    help="design-speed points of the reduced sweep on linear tyres, small-angle (0: skip it)")
    ap.add_argument("--reduced-child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--reduced-study", default=str(STUDY), help=argparse.SUPPRESS)
    ap.add_argument("--small-angle", action="store_true", help=argparse.SUPPRESS)  # the child: the closed form
    ap.add_argument("--scalar", action="store_true", help=argparse.SUPPRESS)  # the child: no vector pass
    args = ap.parse_args(argv)
    if args.reduced_child:
        return reduced_child(args.reduced_points, Path(args.reduced_study), args.small_angle, args.scalar)

    load_start = os.getloadavg()[0]
    study = load_study(STUDY)
    speeds = list(study.maneuver.speeds)
    ns, R = len(speeds), float(study.maneuver.radius or 0.0)  # a fixed path: its radius
    model = SweepModel.from_study(study, backend="c")
    f = model.casadi_function
    D = samples("lhs", [v.bounds for v in study.variables], points=args.designs, seed=0)
    V = np.full(len(D), R)
    n_eval = len(D) * ns  # design-speed evaluations
    results = []

    g = point_function(study)
    pts = [(D[i % len(D)], speeds[i % ns]) for i in range(args.loop_points)]
    t = median_time(lambda: [g(d, v, R) for d, v in pts], args.repeats)
    results.append(("per-point loop (Python, casadi call per design x speed)", len(pts) / t, None, None))
    designs = D[: args.loop_points // ns]
    t = median_time(lambda: [f(d, R) for d in designs], args.repeats)
    results.append(("per-design loop (Python, casadi call per design)", len(designs) * ns / t, None, None))

    n_vm = min(len(D), 50_000)
    for label, ev in (("casadi Function.map, serial", _MapEvaluator(f)),
                      ("casadi Function.map, thread x2", _MapEvaluator(f, "thread", 2))):
        ev(D[:n_vm], V[:n_vm])  # build the map once
        t = median_time(lambda: ev(D[:n_vm], V[:n_vm]), args.repeats)
        results.append((label, n_vm * ns / t, None, None))

    c = CompiledFunction(f)
    Y_vm = _MapEvaluator(f)(D[:n_vm], V[:n_vm])
    assert np.array_equal(c(D[:n_vm], V[:n_vm]), Y_vm), "compiled C and casadi's VM must agree"
    out = np.empty((len(D), c.ny))  # one output buffer, reused: the evaluator alone, without page faults
    raw = {}
    c(D, V, out=out)  # the buffer's pages mapped once
    raw_cpu = n_eval / median_time(lambda: c(D, V, out=out), args.repeats, time.process_time)  # points per CPU-second
    for threads in (1, 2):
        t = median_time(lambda: c(D, V, threads=threads, out=out), args.repeats)
        raw[threads] = n_eval / t
        results.append((f"compiled casadi C, {threads} thread{'s' if threads > 1 else ''}", raw[threads], None, None))
    t = median_time(lambda: chunk_tables(model, 0, D), args.repeats)
    results.append(("sweep rows (compiled, 1 thread, + Arrow columns)", n_eval / t, None, None))

    # reduced sweep: no rows, reduced on the workers (optim.sweep._reduce), in a fresh process so that its
    # memory is its own (forked workers would otherwise carry this process's arrays)
    proc = subprocess.run([sys.executable, __file__, "--reduced-child", "--reduced-points", str(args.reduced_points)],
                          capture_output=True, text=True, check=True)
    red = json.loads(proc.stdout.strip().splitlines()[-1])
    mf = None
    if args.mf_points:
        proc = subprocess.run([sys.executable, __file__, "--reduced-child", "--reduced-points", str(args.mf_points),
                               "--reduced-study", str(MF_STUDY)], capture_output=True, text=True, check=True)
        mf = json.loads(proc.stdout.strip().splitlines()[-1])

    # the closed form (linear tyres, small-angle kinematics): the vector pass and the fused scalar loop in turn
    linear: dict[str, list] = {"vector": [], "scalar": []}
    for _ in range(3 if args.linear_points else 0):
        for route in linear:
            cmd = [sys.executable, __file__, "--reduced-child", "--reduced-points", str(args.linear_points), "--small-angle"]
            proc = subprocess.run(cmd + (["--scalar"] if route == "scalar" else []), capture_output=True, text=True, check=True)
            linear[route].append(json.loads(proc.stdout.strip().splitlines()[-1]))

    # stored sweeps: rows/s, bytes per row and MB/s against the disk's own sequential write figure
    workers = os.cpu_count() or 1
    stored = []
    disk = 0.0
    if not args.no_stored:
        disk = dd_write_bandwidth()
        formats: tuple[tuple[str, dict], ...] = (("snappy, float64, every column on every row (default)", {}),
                   ("no compression, float64", {"compression": "none"}),
                   ("no compression, float32, per-design side table", {"compression": "none", "precision": "float32",
                                                                       "design_table": True}),
                   ("snappy, float32, per-design side table", {"precision": "float32", "design_table": True}))
        base = {"points": args.stored_designs, "method": "lhs", "seed": 0, "chunk_size": 50_000}
        for label, fmt in formats:
            spec = study.block("sweep").model_copy(update={**base, **fmt})
            with tempfile.TemporaryDirectory(dir=ROOT) as tmp:  # the project's disk, not a RAM /tmp
                runs = [run_sweep(study, spec, Path(tmp) / "sweep", "benchmark", workers=workers, progress=False)[0]
                        for _ in range(max(1, args.repeats // 2))]
            wall = statistics.median(r["wall_time"] for r in runs)
            n_rows = args.stored_designs * ns
            stored.append((label, n_rows / wall, runs[0]["bytes"] / n_rows, runs[0]["bytes"] / wall))

    load = os.getloadavg()[0]
    print(f"# Sweep throughput: `{STUDY.relative_to(ROOT)}`")
    print()
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, load average {load_start:.2f} "
          f"at the start and {load:.2f} at the end; {len(study.variables)} variables, {ns} speeds, {len(D)} designs = {n_eval} design-speed points; "
          f"median of {args.repeats} runs; graph {f.n_instructions()} instructions per design")
    print()
    loop = results[0][1]
    print("| route | design-speed points/s | x per-point loop |")
    print("|---|---|---|")
    for label, rate, *_ in results:
        print(f"| {label} | {rate:.3g} | {rate / loop:.1f} |")
    print()
    if stored:
        print(f"Stored sweeps ({workers} workers, {args.stored_designs} designs x {ns} speeds in Parquet chunks of 50 000 "
              f"designs on the project's disk, median of {max(1, args.repeats // 2)}; the disk's own "
              f"`dd` sequential write with fdatasync: {disk / 1e6:.0f} MB/s). Goal: half the disk's bandwidth or 1e7 rows/s, "
              "whichever is fewer rows/s.")
        print()
        print("| format | rows/s | bytes/row | MB/s written | goal [rows/s] | share of the goal |")
        print("|---|---|---|---|---|---|")
        for label, rate, bpr, bps in stored:
            goal = min(1e7, 0.5 * disk / bpr)
            print(f"| {label} | {rate:.3g} | {bpr:.1f} | {bps / 1e6:.0f} | {goal:.3g} | {rate / goal:.0%} |")
        print()
    rate = red["points_per_second"]
    print(f"Reduced sweep (`store: reduced`, no rows on disk): {red['n_points']:.3g} design-speed points "
          f"({red['n_designs']:.3g} Sobol designs) in {red['wall_time']:.1f} s, {red['executor']}; largest process "
          f"resident memory {red['max_rss_mb']:.0f} MB; it used {red['cpu_s']:.0f} CPU-s. Goal: 2e7 points/s. "
          f"Shares: its points/s over the compiled evaluator's alone (outputs into a reused buffer, 2 threads) in this "
          f"run, and its points per CPU-second over the evaluator's on 1 thread ({raw_cpu:.3g}), which the machine's "
          f"load hardly changes.")
    print()
    print("| sweep | points | wall [s] | points/s | goal | share of compiled C x2 | points per CPU-s, share of compiled C | "
          "memory (largest process) |")
    print("|---|---|---|---|---|---|---|---|")
    per_cpu = red["n_points"] / red["cpu_s"]
    print(f"| reduced, {red['executor']} | {red['n_points']:.3g} | {red['wall_time']:.1f} | {rate:.3g} | >= 2e7 "
          f"({rate / 2e7:.0%}) | {rate / raw[2]:.0%} | {per_cpu:.3g}, {per_cpu / raw_cpu:.0%} | {red['max_rss_mb']:.0f} MB |")
    if mf is not None:
        print()
        print(f"Reduced sweep on Magic Formula tyres (`{MF_STUDY.relative_to(ROOT)}`: the same vehicle, variables and "
              "speeds on its 315/80R22.5 Magic Formula tyres with load transfer; `optim.sweep._saturating`: the fast "
              "Newton pass on the vectorised batch C, the designs it misses re-solved by the robust graph), "
              f"{mf['n_points']:.3g} design-speed points, {mf['executor']}, {mf['cpu_s']:.0f} CPU-s, "
              f"{mf['resolved_designs']} of {mf['n_designs']:.3g} designs re-solved. Goal: {MF_GOAL:.0e} points/s on 2 cores.")
        print()
        print("| sweep | points | wall [s] | points/s | goal | points per CPU-s | memory (largest process) |")
        print("|---|---|---|---|---|---|---|")
        r = mf["points_per_second"]
        print(f"| reduced, Magic Formula tyres, {mf['executor']} | {mf['n_points']:.3g} | {mf['wall_time']:.1f} | {r:.3g} "
              f"| >= {MF_GOAL:.0e} ({r / MF_GOAL:.2f}x) | {mf['n_points'] / mf['cpu_s']:.3g} | {mf['max_rss_mb']:.0f} MB |")
    if linear["vector"]:
        print_linear(linear)


def reduced_child(points: int, path: Path = STUDY, small_angle: bool = False, scalar: bool = False) -> None:
    """The reduced sweep of ``points`` design-speed points of the study at ``path`` on every core; prints
    its summary as JSON. ``small_angle``: on the small-angle kinematics (with the study's linear tyres, the closed
    form); ``scalar``: without the vector pass (``optim.sweep._reduce.VECTOR_MIN``), the fused scalar loop."""
    if small_angle:
        import yaml

        data = yaml.safe_load(path.read_text())
        data["vehicle"]["kinematics"] = "small_angle"
        study = load_study(data)
    else:
        study = load_study(path)
    if scalar:
        import optim.sweep._reduce as reduce

        reduce.VECTOR_MIN = 2 ** 62
    ns = len(study.maneuver.speeds)
    spec = study.block("sweep").model_copy(update={"method": "sobol", "points": points // ns, "seed": 0,
                                                   "store": "reduced", "chunk_size": 200_000})
    with tempfile.TemporaryDirectory(dir=ROOT) as tmp:
        cpu = time.process_time()
        summary = run_reduced(study, spec, Path(tmp) / "sweep", workers=os.cpu_count() or 1, progress=False)[0]
        cpu = time.process_time() - cpu
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    summary["worker_rss_mb"] = kids.ru_maxrss / 1024  # forked workers: their own peak (Linux: kB)
    summary["max_rss_mb"] = max(summary["worker_rss_mb"], peak_rss_mb())
    summary["cpu_s"] = kids.ru_utime + kids.ru_stime + cpu  # the workers and the merging process, during the sweep
    print(json.dumps({k: summary[k] for k in ("n_points", "n_designs", "wall_time", "points_per_second", "executor",
                                              "max_rss_mb", "worker_rss_mb", "cpu_s", "resolved_designs", "vector_width")}))


def print_linear(linear: dict[str, list]) -> None:
    """The closed form's reduced sweeps: the vector pass against the fused scalar loop, run in turn."""
    med = {route: {k: statistics.median(r[k] for r in runs) for k in ("points_per_second", "cpu_s", "wall_time")}
           for route, runs in linear.items()}
    first = linear["vector"][0]
    print()
    print(f"Reduced sweep on linear tyres, small-angle kinematics (the closed form: `{STUDY.relative_to(ROOT)}` with "
          f"`kinematics: small_angle`), {first['n_points']:.3g} design-speed points, {first['executor']}, the vector pass "
          f"({first['vector_width']} designs per instruction; `optim.sweep._reduce.vector_pass`) and the fused scalar loop "
          f"in turn, medians of {len(linear['vector'])} runs each (its kernel compiled once, in the per-user cache). "
          "Goal: 2e7 points/s on 2 cores.")
    print()
    print("| sweep | points/s | CPU [s] | wall [s] | goal | vector over scalar |")
    print("|---|---|---|---|---|---|")
    for route, label in (("vector", "vector pass"), ("scalar", "fused scalar loop")):
        m = med[route]
        ratio = med["vector"]["points_per_second"] / med["scalar"]["points_per_second"]
        goal = f">= 2e7 ({m['points_per_second'] / 2e7:.2f}x)" if route == "vector" else "-"
        print(f"| reduced, linear tyres, small-angle, {label} | {m['points_per_second']:.3g} | {m['cpu_s']:.1f} | "
              f"{m['wall_time']:.2f} | {goal} | {f'{ratio:.2f}x' if route == 'vector' else '-'} |")


def peak_rss_mb() -> float:
    """This process's peak resident memory since it started (VmHWM; ru_maxrss would count the parent it forked from)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def dd_write_bandwidth(mb: int = 512) -> float:
    """Bytes/s of ``dd`` writing ``mb`` MiB to the project's disk with fdatasync (the disk's own figure)."""
    with tempfile.TemporaryDirectory(dir=ROOT) as tmp:
        proc = subprocess.run(["dd", "if=/dev/zero", f"of={Path(tmp) / 'dd.bin'}", "bs=1M", f"count={mb}",
                               "conv=fdatasync"], capture_output=True, text=True)
    line = proc.stderr.strip().splitlines()[-1]  # "... bytes (...) copied, 1.2 s, 440 MB/s"
    seconds = float(line.split(",")[-2].split()[0])
    return mb * 1024 * 1024 / seconds


if __name__ == "__main__":
    from _record import record

    if "--reduced-child" in sys.argv:  # a measurement the parent reads from stdout: never recorded on its own
        sys.exit(main())
    record("sweep_throughput", main)  # prints, and writes the figures into docs/performance.md
