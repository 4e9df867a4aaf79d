"""A multistart of 8 IPOPT solves on one reused nlpsol against 8 solves that each build their own,
side by side in one run (medians of several runs; prints a Markdown table).

    python benchmarks/solver_reuse.py [--speeds N] [--starts K] [--repeats R]

The problem is the main study's (``studies/heavy_passenger_vehicle.yaml``: 4 axles, the second
axle's steer gain, the understeer gradient within 25 %, max-axle objective) on a fixed path driven
at N speeds (default 50, 10-100 km/h). Both routes solve the same K Sobol starts
(``optim.search._multistart.spread``) with ``optim.solvers._ipopt.solve``:

- fresh builds: the shared nlpsol is dropped before each start (``ipopt.clear_solvers``), so each
  start builds the problem structure's parametric NLP and its nlpsol (what every solve did before);
- reused: one nlpsol for the problem structure, built by the first start (``optim.solvers._ipopt._nlp``).

Every route solves the same NLP: the problem's own constraints without the rows that others imply
(``optim.problem.implied_rows``), so the comparison is of builds, not of NLP sizes.

Also: the same starts on problems that differ only in numbers (the study with its yaw inertia scaled
by 0.9-1.3: variants, compare rows, other studies of one structure), one shared nlpsol against one
built per problem. Wall and CPU time (``time.process_time``: what the process itself used, the better
measure on a loaded machine) side by side, medians.

Goal: the reused multistart at least 5x faster than the fresh builds at 50 speeds. The
reused route solves on the nlpsol that the first solve of the structure built (in a run: the core's
optimum), so its 8 solves build nothing. The three routes run one after the other in each round,
and each speed-up is the median of the rounds' own ratios (``interleaved``).
It also reports the compiled sweep evaluator's build: compiling its C source against loading the
library from the per-user cache (``optim.sweep._compiled``).
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from optim import Caches  # noqa: E402
from optim.pipeline import load_study  # noqa: E402
from optim.problem import build_problem  # noqa: E402
from optim.search._multistart import spread  # noqa: E402
from optim.solvers import _ipopt as ipopt  # noqa: E402

STUDY = ROOT / "studies" / "heavy_passenger_vehicle.yaml"
GOAL = 5.0


def study_at(n_speeds: int):
    """The main study with ``n_speeds`` speeds (its YAML with ``speeds_kmh`` replaced, validated as usual)."""
    import yaml

    spec = yaml.safe_load(STUDY.read_text())
    spec["maneuver"]["speeds_kmh"] = [round(float(v), 6) for v in np.linspace(10, 100, n_speeds)]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / STUDY.name
        path.write_text(yaml.safe_dump(spec))
        return load_study(path)


def multistart(problems, starts, options, fresh: bool):
    """Solve each start on each problem (one problem: a multistart); ``fresh``: no nlpsol is shared."""
    results = []
    for problem in problems:
        for x0 in starts:
            if fresh:
                ipopt.clear_solvers(problem)
            results.append(ipopt.solve(problem, x0, options))
    return results


def embedded_multistart(problems, starts, options):
    """The route before the parametric NLP: per start, an nlpsol of the problem's own expressions (its
    numbers written into the graph, which folds them: a smaller graph, cheaper to build) and a solve."""
    import casadi as ca

    results = []
    for problem in problems:
        cons = problem.nlp_constraints  # the same NLP as the shared nlpsol's (implied rows dropped)
        lbg = np.concatenate([np.full(c.expr.numel(), c.lower) for c in cons])
        ubg = np.concatenate([np.full(c.expr.numel(), c.upper) for c in cons])
        # the epigraph's variable and, on the exact kinematics or saturating tyres, the steady states: unbounded
        z = problem.nlp_z if problem.nlp_z is not None else ca.SX(0, 1)
        nt, nz = problem.nlp_t.numel(), z.numel()
        free = nt + nz
        lbx, ubx = np.concatenate([problem.lower, np.full(free, -np.inf)]), np.concatenate([problem.upper, np.full(free, np.inf)])
        f0 = float(problem.objective_function()(problem.x0))
        for x0 in starts:
            solver = ca.nlpsol("embedded", "ipopt", {"x": ca.vertcat(problem.d, problem.nlp_t, z), "f": problem.nlp_f / f0,
                                                     "g": ca.vertcat(*[c.expr for c in cons])},
                               {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": options.tol,
                                "ipopt.max_iter": options.max_iter, "ipopt.constr_viol_tol": 1e-9})
            t0 = [problem.objective_at(x0)] if nt else []
            z0 = np.array(problem.z_start(x0)).ravel() if nz else []  # the steady states' start, as the solver's
            sol = solver(x0=np.concatenate([x0, t0, z0]), lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
            results.append(np.array(sol["x"]).ravel()[:len(x0)])
    return results


def interleaved(fns, repeats):
    """(median wall, median CPU, last result, per-round wall times) of each of ``fns``, run one after the
    other in each of ``repeats`` rounds, so that a drift of the machine's speed (other virtual machines
    on the host: a 0.03 s run varies by 2x from minute to minute here) reaches every route alike. The
    speed-ups are medians of the rounds' own ratios."""
    walls, cpus, outs = [[] for _ in fns], [[] for _ in fns], [None] * len(fns)
    for _ in range(repeats):
        for i, fn in enumerate(fns):
            t, c = time.perf_counter(), time.process_time()
            outs[i] = fn()
            walls[i].append(time.perf_counter() - t)
            cpus[i].append(time.process_time() - c)
    return [(statistics.median(w), statistics.median(c), o, w, c) for w, c, o in zip(walls, cpus, outs)]


def ratio(a, b, k=3):
    """Median over the rounds of route a's time over route b's (k = 3: wall times, 4: CPU times)."""
    return statistics.median(x / y for x, y in zip(a[k], b[k]))


def compile_times(study, repeats):
    """(compile, load from cache) seconds of the sweep's compiled evaluator."""
    from optim.sweep import _compiled as compiled
    from optim.sweep._model import SweepModel

    if compiled.compiler() is None:
        return None
    f = SweepModel.from_study(study, None, "c").casadi_function
    cold, warm = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as cache:
            t = time.perf_counter()
            compiled.CompiledFunction(f, Path(cache))
            cold.append(time.perf_counter() - t)
            t = time.perf_counter()
            compiled.CompiledFunction(f, Path(cache))
            warm.append(time.perf_counter() - t)
    return statistics.median(cold), statistics.median(warm)


def main(argv=None):
    from dataclasses import replace

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=int, default=50)
    ap.add_argument("--starts", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    load0 = os.getloadavg()[0]
    study = study_at(args.speeds)
    owner = Caches()  # every problem below shares its nlpsols
    problem = build_problem(study, caches=owner)
    starts = spread(problem.lower, problem.upper, args.starts, "sobol", seed=0)
    variants = [build_problem(replace(study, vehicle=replace(study.vehicle, yaw_inertia=s * study.vehicle.yaw_inertia)),
                              caches=owner)
                for s in np.linspace(0.9, 1.3, 4)]
    rows = []
    for label, problems, n_starts in ((f"a multistart of {args.starts} on one problem", [problem], args.starts),
                                      (f"{len(variants)} problems differing in numbers, 2 starts each", variants, 2)):
        owner.solvers.clear()
        fresh, reused, embedded = interleaved(
            (lambda: multistart(problems, starts[:n_starts], study.solver, fresh=True),
             lambda: multistart(problems, starts[:n_starts], study.solver, fresh=False),
             lambda: embedded_multistart(problems, starts[:n_starts], study.solver)), args.repeats)
        same = all(np.allclose(x.x, y.x, rtol=0, atol=1e-10) and np.allclose(x.x, z, rtol=0, atol=1e-10)
                   for x, y, z in zip(fresh[2], reused[2], embedded[2]))
        rows.append((label, len(problems) * n_starts, fresh, reused, embedded, same, sum(r.success for r in reused[2])))
    print(f"# Solver reuse: IPOPT solves at {args.speeds} speeds, fresh nlpsol builds against one shared nlpsol, "
          f"median of {args.repeats}")
    print()
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, load average "
          f"{load0:.2f} at the start, {os.getloadavg()[0]:.2f} at the end")
    print()
    print("Speed-ups are against the fresh parametric builds (the goal's comparison) and, in brackets, against "
          "fresh builds of the problems' own expressions (numbers written in: the route before).")
    print()
    print("| solves | route | wall [s] | CPU [s] | per solve, CPU [ms] | speed-up, wall | speed-up, CPU | goal | optima |")
    print("|---|---|---|---|---|---|---|---|---|")
    for label, n, fresh, reused, embedded, same, ok in rows:
        # the goal's share: the measured speed-up over the goal's (as the other benchmarks print it)
        goal = f">= {GOAL:g}x: {ratio(fresh, reused) / GOAL:.2f}x" if label.startswith("a multistart") else "-"
        print(f"| {label} | fresh nlpsol of the parametric NLP per solve | {fresh[0]:.3f} | {fresh[1]:.3f} | "
              f"{1e3 * fresh[1] / n:.1f} | 1 | 1 | - | |")
        print(f"| {label} | fresh nlpsol of the problem's own expressions per solve | {embedded[0]:.3f} | {embedded[1]:.3f} | "
              f"{1e3 * embedded[1] / n:.1f} | | | - | |")
        print(f"| {label} | one nlpsol, shared | {reused[0]:.3f} | {reused[1]:.3f} | {1e3 * reused[1] / n:.1f} | "
              f"{ratio(fresh, reused):.1f}x ({ratio(embedded, reused):.1f}x) | {ratio(fresh, reused, 4):.1f}x "
              f"({ratio(embedded, reused, 4):.1f}x) | {goal} | "
              f"{ok} of {n} succeed; {'the same' if same else 'DIFFERENT'} on all three routes (1e-10) |")
    times = compile_times(study, 1)
    if times:
        print()
        print("| compiled sweep evaluator | time [s] |")
        print("|---|---|")
        print(f"| compile its C source (gcc -O3) | {times[0]:.2f} |")
        print(f"| load it from the per-user cache (second run) | {times[1]:.4f} |")


if __name__ == "__main__":
    from _record import record

    record("solver_reuse", main)  # prints, and writes the figures into docs/performance.md
