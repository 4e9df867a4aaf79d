"""The duty-cycle optimum on real-vehicle physics: IPOPT over a 1e4-station duty cycle with two load cases.

    python benchmarks/duty_cycle.py [--repeats R]

1. The regional road of ``studies/routes_regional_truck.yaml`` (10 415 stations of
   2 m; stops, depot turns, roundabouts, a junction) with its laden and unladen load
   cases, on the Magic Formula truck tyres (``tyre_model: magic_formula``) and the exact
   single-track kinematics; max-axle objective over front2's steering relation, the
   study's handling constraint. Build + IPOPT solve, as ``optim.routes._duty`` does in a
   run, for each way of differentiating through the stations' Newton solve
   (``optim.routes._newton.DERIVATIVES``):

   - ``gradient`` (the default): one Newton step through the Jacobian at the solve,
     held constant; exact value and gradient, IPOPT's limited-memory Hessian;
   - ``hessian``: two Newton steps from the solve; exact Hessian (unrolled graph);
   - ``rootfinder``: casadi's rootfinder from the solve; exact Hessian by the
     implicit function theorem.

   Each in the virtual machine, as a run evaluates it; the default also with its
   station solves compiled (the API: the compiled station, built once per tyre setup,
   is not timed). The variants are interleaved (each round times every one once);
   every round builds the problem afresh (no station solve remembered from an earlier
   round). IPOPT's own split of the time (building the nlpsol, evaluating constraints,
   their Jacobian and the Hessian, the station solves inside them) is printed from the
   median round. Every variant reaches the same optimum (checked to 1e-7).
2. The shipped truck study (both routes, linear tyres, its real-vehicle defaults:
   the exact single-track kinematics) against the same duty cycle on the small-angle
   single track, the model of the shipped results before the exact kinematics:
   goal at most 3x, interleaved.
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
import yaml  # noqa: E402

from optim.pipeline import load_study  # noqa: E402
from optim.problem import build_problem  # noqa: E402
from optim.routes import _duty as duty  # noqa: E402
from optim.routes import _loadcases as loadcases  # noqa: E402
from optim.routes import _newton as newton  # noqa: E402
from optim.routes import build  # noqa: E402
from optim.routes._spec import RouteBlockSpec  # noqa: E402

STUDY = ROOT / "studies" / "routes_regional_truck.yaml"
GOAL_S = 5.0  # the Magic Formula, exact-kinematics optimum over 1e4 stations and two load cases, 2 cores
GOAL_RATIO = 3.0  # the shipped truck route on its real-vehicle defaults against the small-angle single track


def study_file(folder, vehicle, road_only):
    data = yaml.safe_load(STUDY.read_text())
    data["vehicle"].update(vehicle)
    if road_only:
        data["route"]["routes"] = [dict(data["route"]["routes"][0], share=1.0)]
    path = Path(folder) / f"duty_{len(list(Path(folder).iterdir()))}.yaml"
    path.write_text(yaml.safe_dump(data))
    return load_study(path)


def problem_parts(study):
    from optim.core._steering_lock import drivable
    from optim.routes._checks import routes_of

    block = RouteBlockSpec.model_validate(study.spec["route"])
    cases, _ = loadcases.resolve(block, study.vehicle)
    if len(block.routes) == 1:
        routes = [build(block.routes[0], block.profile, STUDY.parent)]
    else:
        routes = drivable(routes_of(block, STUDY.parent), block, [c.vehicle for c in cases])
    return block, cases, routes


class Split:
    """IPOPT's and the station solves' time inside one solve."""

    def __init__(self):
        self.build = 0.0
        self.stats = {}
        self.stations = 0.0
        self.calls = 0

    def __enter__(self):
        self._nlpsol, self._sv, self._wv = ca.nlpsol, newton.station_values, newton.warm_station_values
        split = self

        def nlpsol(*a, **k):
            t = time.perf_counter()
            s = split._nlpsol(*a, **k)
            split.build += time.perf_counter() - t
            split.solver = s
            return s

        def timed(fn):
            def wrapped(*a, **k):
                t = time.perf_counter()
                out = fn(*a, **k)
                split.stations += time.perf_counter() - t
                split.calls += 1
                return out
            return wrapped

        ca.nlpsol, newton.station_values, newton.warm_station_values = nlpsol, timed(self._sv), timed(self._wv)
        return self

    def __exit__(self, *exc):
        ca.nlpsol, newton.station_values, newton.warm_station_values = self._nlpsol, self._sv, self._wv
        st = self.solver.stats()
        self.stats = {k[len("t_wall_nlp_"):]: (st[k], st["n_call_nlp_" + k[len("t_wall_nlp_"):]])
                      for k in st if k.startswith("t_wall_nlp_") and st[k] > 0}

    def text(self):
        parts = [f"nlpsol build {self.build:.2f} s"]
        parts += [f"{k} {t:.2f} s ({n} calls)" for k, (t, n) in sorted(self.stats.items())]
        parts.append(f"of which station solves {self.stations:.2f} s ({self.calls} calls)")
        return "; ".join(parts)


def solve_once(study, parts, derivatives, compiled):
    """Build + IPOPT as ``optim.routes._duty`` in a run, the route graphs afresh (nothing remembered)."""
    newton.DERIVATIVES = derivatives
    newton.AUTO_COMPILE, newton.COMPILE_MIN = compiled, (0 if compiled else newton.COMPILE_MIN)
    block, cases, routes = parts
    t, cpu = time.perf_counter(), time.process_time()
    with Split() as split:
        prob = duty.build(study, routes, cases, block, "max_axle", (0, 1, 2, 3))
        duty.add_study_constraints(prob, build_problem(study))
        res = duty.solve(prob)
    split.cpu = time.process_time() - cpu
    return time.perf_counter() - t, res, split


def real_vehicle(repeats: int, folder: str) -> None:
    study = study_file(folder, {"tyre_model": "magic_formula", "kinematics": "exact"}, road_only=True)
    parts = problem_parts(study)
    n = sum(r.n for r in parts[2])
    bent = sum(int(((r.curvature != 0) | (r.crossfall != 0)).sum()) for r in parts[2])
    variants = {"one step, limited-memory Hessian (default)": ("gradient", False),
                "two Newton steps, exact Hessian": ("hessian", False),
                "rootfinder (IFT), exact Hessian": ("rootfinder", False),
                "one step, limited-memory Hessian, station solves compiled": ("gradient", True)}
    t = time.perf_counter()
    for setup, n_axles in {(c.vehicle.tyre_setup(), c.vehicle.n_axles) for c in parts[1]}:
        newton.compile_stations(setup, n_axles, ("beta", "steer"))  # once per tyre setup (API), not timed below
        newton.compiled_warm_function(setup)
    t_compile = time.perf_counter() - t
    for der, comp in variants.values():  # SX graphs of each variant built once per process, not timed
        solve_once(study, parts, der, comp)
    runs: dict[str, list] = {k: [] for k in variants}
    for _ in range(repeats):
        for label, (der, comp) in variants.items():
            runs[label].append(solve_once(study, parts, der, comp))
    newton.DERIVATIVES, newton.AUTO_COMPILE = "gradient", False
    ref = runs[next(iter(variants))][0][1]
    base = statistics.median(r[0] for r in runs[next(iter(variants))])
    print(f"IPOPT over a {n}-station duty cycle (regional road, {bent} stations in bends: Newton-solved), 2 load cases (laden 32 t, unladen 13 t), Magic Formula "
          f"truck tyres, exact single-track kinematics, max-axle objective over front2's steering relation; "
          f"build + solve, medians of {repeats} interleaved rounds.\n")
    print("| what | goal | measured |")
    print("|---|---|---|")
    for label, rs in runs.items():
        med = statistics.median(r[0] for r in rs)
        t, res, split = sorted(rs, key=lambda r: r[0])[len(rs) // 2]
        assert res["success"], (label, res)
        dx = abs(res["x"][0] - ref["x"][0])
        assert dx < 1e-7, (label, res["x"], ref["x"])
        goal = f"<= {GOAL_S:.0f} s" if "default" in label or "compiled" in label else "-"
        ratio = f"{med / GOAL_S:.2f}x the goal; " if goal != "-" else ""
        cpu = statistics.median(r[2].cpu for r in rs)
        print(f"| {label} | {goal} | {med:.2f} s, CPU {cpu:.2f} s ({ratio}{med / base:.2f}x the default), "
              f"{res['iterations']} iterations, "
              f"s_front2 = {res['x'][0]:.8f} (differs by {dx:.1e}); {split.text()} |")
    print(f"| compiling the station solves (once per tyre setup, both load cases) | - | {t_compile:.2f} s |")


def shipped(repeats, folder):
    exact = load_study(STUDY)
    small = study_file(folder, {"kinematics": "small_angle"}, road_only=False)
    parts = {"exact": (exact, problem_parts(exact)), "small_angle": (small, problem_parts(small))}
    for s, p in parts.values():
        solve_once(s, p, "gradient", False)
    runs = {k: [] for k in parts}
    for _ in range(repeats):
        for k, (s, p) in parts.items():
            runs[k].append(solve_once(s, p, "gradient", False))
    med = {k: statistics.median(r[0] for r in v) for k, v in runs.items()}
    cpu = {k: statistics.median(r[2].cpu for r in v) for k, v in runs.items()}
    n = sum(r.n for r in parts["exact"][1][2])
    it = {k: v[0][1]["iterations"] for k, v in runs.items()}
    ratio = med["exact"] / med["small_angle"]
    print(f"| `studies/routes_regional_truck.yaml` as shipped ({n} stations, 2 routes, 2 load cases, linear tyres): "
          f"exact single track against the small-angle single track (medians of {repeats} interleaved rounds) | "
          f"<= {GOAL_RATIO:.0f}x | {ratio:.2f}x ({ratio / GOAL_RATIO:.2f}x the goal; CPU "
          f"{cpu['exact'] / cpu['small_angle']:.2f}x): {med['exact']:.2f} s, CPU {cpu['exact']:.2f} s "
          f"({it['exact']} iterations) against {med['small_angle']:.2f} s, CPU {cpu['small_angle']:.2f} s "
          f"({it['small_angle']}) |")


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args(argv)
    load = os.getloadavg()
    print(f"Load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores.\n")
    with tempfile.TemporaryDirectory() as folder:
        real_vehicle(a.repeats, folder)
        shipped(a.repeats, folder)


if __name__ == "__main__":
    from _record import record

    record("duty_cycle", main)  # prints, and writes the figures into docs/performance.md
