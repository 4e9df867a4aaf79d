"""IPOPT (casadi, exact derivatives) against scipy's SLSQP with finite-difference gradients on the
same problem: iterations, evaluations, wall time and the optimum reached (medians of several runs).

    python benchmarks/ipopt_vs_slsqp.py [--repeats R]

The problem: the 4-axle heavy passenger vehicle (realistic unequal loads, the main study's
preset) on a 200 m circle at 20-100 km/h (100 m would ask more than its tyres hold), three design
variables (steer gain of front2, Ld, Lt), the worst axle's wear (``max_axle``) subject to the
understeer gradient within 25 % of the original, built by ``optim.problem.build_problem``. Both
solvers get the same smooth NLP: the epigraph form (variables d and t, minimise t with
t >= W_i; on the preset's exact kinematics the steady states too, held by equality rows), the same constraints (``Problem.nlp_constraints``: implied rows dropped) and bounds, the same objective scaling (1 / f at the start)
and the same start. SLSQP gets no derivatives: scipy approximates the gradient and the
constraint Jacobian by 2-point finite differences. Both use casadi Functions of the same graph
for f and g.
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

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

from optim.pipeline import load_study  # noqa: E402
from optim.problem import build_problem  # noqa: E402
from optim.solvers import _ipopt as ipopt  # noqa: E402

STUDY = """
study: ipopt_vs_slsqp
vehicle: {preset: heavy_passenger_vehicle_unequal}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 40, 60, 80, 100]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
    - {name: Ld, bounds: [1.5, 2.5]}
    - {name: Lt, bounds: [1.1, 2.0]}
  constraints:
    - {metric: understeer_gradient, max_rel_change: 0.25}
objective: {measure: max_axle}
"""


def slsqp(problem):
    """SLSQP on the same NLP as ``optim.solvers._ipopt``, finite-difference derivatives."""
    start = time.perf_counter()
    # the epigraph's variable and, on the exact kinematics or saturating tyres, the steady states, as IPOPT's NLP has them
    states = problem.nlp_z if problem.nlp_z is not None else ca.SX(0, 1)
    x = ca.vertcat(problem.d, problem.nlp_t, states)
    f0 = problem.objective_at(problem.x0)
    f = ca.Function("f", [x], [problem.nlp_f / f0])
    g = ca.Function("g", [x], [ca.vertcat(*[c.expr for c in problem.nlp_constraints])])
    lbg = np.concatenate([np.full(c.expr.numel(), c.lower) for c in problem.nlp_constraints])
    ubg = np.concatenate([np.full(c.expr.numel(), c.upper) for c in problem.nlp_constraints])
    eq = np.flatnonzero(lbg == ubg)  # the steady-state equations
    lo_i, hi_i = (np.flatnonzero(np.isfinite(lbg) & (lbg != ubg)), np.flatnonzero(np.isfinite(ubg) & (lbg != ubg)))
    count = {"f": 0, "g": 0}

    def fun(z):
        count["f"] += 1
        return float(f(z))

    def ineq(z):
        count["g"] += 1
        gz = np.array(g(z)).ravel()
        return np.concatenate([gz[lo_i] - lbg[lo_i], ubg[hi_i] - gz[hi_i]])

    def equal(z):
        return np.array(g(z)).ravel()[eq] - lbg[eq]

    x0 = np.asarray(problem.x0, float)
    t0 = [problem.objective_at(x0)] if problem.nlp_t.numel() else []
    s0 = np.array(problem.z_start(x0)).ravel() if states.numel() else []  # the steady states' start, as IPOPT's
    z0 = np.concatenate([x0, t0, s0])
    bounds = list(zip(problem.lower, problem.upper)) + [(None, None)] * (problem.nlp_t.numel() + states.numel())
    constraints = [{"type": "ineq", "fun": ineq}] + ([{"type": "eq", "fun": equal}] if eq.size else [])
    res = minimize(fun, z0, method="SLSQP", bounds=bounds, constraints=constraints, options={"maxiter": 500, "ftol": 1e-12})
    wall = time.perf_counter() - start
    d = res.x[: len(problem.lower)]
    return {"x": d, "fun": problem.objective_at(d), "iterations": res.nit,
            "f_evals": count["f"], "g_evals": count["g"], "wall_time": wall, "success": bool(res.success),
            "message": res.message}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "study.yaml"
        path.write_text(STUDY)
        study = load_study(path)
    problem = build_problem(study)
    runs_i = [ipopt.solve(problem, None, study.solver) for _ in range(args.repeats)]
    runs_s = [slsqp(problem) for _ in range(args.repeats)]
    ri, rs = runs_i[0], runs_s[0]
    t_i = statistics.median(r.wall_time for r in runs_i)
    t_s = statistics.median(r["wall_time"] for r in runs_s)
    ev = ri.evaluations
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
    print(f"IPOPT vs SLSQP (finite differences): 4 axles, {len(problem.variables)} variables "
          f"({', '.join(v.label for v in problem.variables)}), objective {problem.measure}, "
          f"{sum(c.expr.numel() for c in problem.nlp_constraints)} constraint rows; median wall time of {args.repeats} runs")
    print(f"{'solver':34s} {'status':18s} {'iter':>5s} {'f evals':>8s} {'g evals':>8s} {'wall [s]':>9s} {'objective [N m]':>16s}  design")
    print(f"{'IPOPT (exact grad + Hessian)':34s} {ri.status:18s} {ri.iterations:5d} {ev.get('nlp_f', 0):8d} "
          f"{ev.get('nlp_g', 0):8d} {t_i:9.4f} {ri.fun:16.8g}  {np.round(ri.x, 6).tolist()}")
    print(f"{'  + gradient/Jacobian/Hessian evals':34s} {'':18s} {'':5s} {ev.get('nlp_grad_f', 0):8d} "
          f"{ev.get('nlp_jac_g', 0):8d} {'':9s} {'':16s}  (Hessian: {ev.get('nlp_hess_l', 0)})")
    print(f"{'SLSQP (2-point finite diff.)':34s} {('success' if rs['success'] else 'failed'):18s} {rs['iterations']:5d} "
          f"{rs['f_evals']:8d} {rs['g_evals']:8d} {t_s:9.4f} {rs['fun']:16.8g}  {np.round(rs['x'], 6).tolist()}")
    rel = (rs["fun"] - ri.fun) / ri.fun
    print(f"same optimum: objective differs by {rel:+.2e} (relative), design by {np.max(np.abs(rs['x'] - np.array(ri.x))):.2e} (max abs)")
    print(f"ratios SLSQP / IPOPT: wall time {t_s / t_i:.2f}, iterations {rs['iterations'] / max(1, ri.iterations):.2f}, "
          f"objective evaluations {rs['f_evals'] / max(1, ev.get('nlp_f', 1)):.2f}")
    print(f"(SLSQP message: {rs['message']})")


if __name__ == "__main__":
    from _record import record

    record("ipopt_vs_slsqp", main)  # prints, and writes the figures into docs/performance.md
