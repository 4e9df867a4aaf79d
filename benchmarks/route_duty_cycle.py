"""IPOPT optimum over a 1e4-station duty cycle with two load cases, against a per-station graph.

    python benchmarks/route_duty_cycle.py [--repeats R]

The duty cycle: the regional road of ``studies/routes_regional_truck.yaml``
(10 415 stations of 2 m, speed profile with stops) with its laden and unladen
load cases, max-axle objective over the steering relation of axle 2.

Vectorised: ``optim.routes._duty`` (each route one casadi Function of all its
stations; exact gradient and Hessian through the whole route). Loop: the same
objective assembled in Python station by station (one casadi call node per
station and load case), the way a naive implementation would build it, solved
by the same IPOPT. Times are build + solve; both reach the same optimum
(checked). Medians of R runs; prints the machine load.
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

from models.route import param_args, stations_function  # noqa: E402
from models.vehicle import VehicleParams  # noqa: E402
from optim.core._design import design_function  # noqa: E402
from optim.pipeline import load_study  # noqa: E402
from optim.problem import build_problem  # noqa: E402
from optim.routes import _duty as duty  # noqa: E402
from optim.routes import _loadcases as loadcases  # noqa: E402
from optim.routes import build  # noqa: E402
from optim.routes._spec import RouteBlockSpec  # noqa: E402

GOAL_S = 5.0  # the duty-cycle optimum over 1e4 stations and two load cases, on 2 cores


def vectorised(study, r, cases, block):
    prob = duty.build(study, [r], cases, block, "max_axle", (0, 1, 2, 3))
    duty.add_study_constraints(prob, build_problem(study))
    return duty.solve(prob)


def looped(study, r, cases, block):
    """The same duty objective, one casadi call per station (Python loop), the same IPOPT."""
    prob = duty.build(study, [r], cases, block, "max_axle", (0, 1, 2, 3))  # for bounds, start and constraints
    duty.add_study_constraints(prob, build_problem(study))
    one = stations_function(4, 1)
    d = prob.d
    per_case = []
    for lc in cases:
        data = duty.axle_data(block.longitudinal, lc.vehicle)
        x, C, s, load = design_function(lc.vehicle, study.variables)(d)
        base = lc.vehicle.params()
        p = VehicleParams(x=x, cornering_stiffness=C, steer=s, load=load, mass=base.mass, yaw_inertia=base.yaw_inertia,
                          reference_load=base.reference_load)
        args = param_args(p, ca.DM(data.longitudinal_stiffness), ca.DM(data.drive_split), ca.DM(data.brake_split), 0.0)
        w = 0
        for i in range(r.n):
            w = w + one(*args, r.curvature[i], r.speed[i], r.acceleration[i], r.crossfall[i], r.grade[i])[7] * r.ds[i]
        per_case.append(w / r.distance)
    expected = sum(lc.share * w for lc, w in zip(cases, per_case))
    prob.terms = [expected[i] for i in range(4)]
    obj = prob.terms[0]
    for t in prob.terms[1:]:
        obj = ca.fmax(obj, t)
    prob.objective = obj
    prob.__dict__.pop("_functions", None)  # the objective changed: rebuild its functions
    return duty.solve(prob)


def kind_route(path):
    """The core study under ``maneuver: {kind: route}`` on the same road (study vehicle, laden): load + IPOPT."""
    from optim.core._optimize import solve_local

    study = load_study(path)
    problem = build_problem(study)
    return solve_local(problem), study.maneuver.route["stations"]


def median(fn, repeats):
    times, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    import tempfile

    import yaml

    # the per-station graph is the small-angle single track's (models.route.stations_function): so is the vectorised
    # route's here (the shipped study runs on the exact kinematics, benchmarks/duty_cycle.py)
    data = yaml.safe_load((ROOT / "studies" / "routes_regional_truck.yaml").read_text())
    data["vehicle"]["kinematics"] = "small_angle"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "routes_regional_truck.yaml"
        path.write_text(yaml.safe_dump(data))
        study = load_study(path)
    block = RouteBlockSpec.model_validate(study.spec["route"])
    cases, _ = loadcases.resolve(block, study.vehicle)
    r = build(block.routes[0], block.profile, ROOT / "studies")
    t_vec, res_vec = median(lambda: vectorised(study, r, cases, block), args.repeats)
    t_loop, res_loop = median(lambda: looped(study, r, cases, block), max(1, args.repeats // 3))
    assert res_vec["success"] and res_loop["success"], (res_vec, res_loop)
    assert abs(res_vec["x"][0] - res_loop["x"][0]) < 1e-6, (res_vec["x"], res_loop["x"])
    load = os.getloadavg()
    print(f"IPOPT over a {r.n}-station duty cycle (`studies/routes_regional_truck.yaml`'s regional road), 2 load cases, "
          f"max-axle objective, 1 variable, small-angle single track; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
          f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores")
    print()
    print("| what | goal | measured |")
    print("|---|---|---|")
    print(f"| IPOPT over the {r.n}-station duty cycle with two load cases, build + solve (route Functions, median of "
          f"{args.repeats}) | <= {GOAL_S:g} s | {t_vec:.2f} s ({t_vec / GOAL_S:.2f}x the goal), {res_vec['iterations']} "
          f"iterations, s_front2 = {res_vec['x'][0]:.6f}: {t_loop / t_vec:.1f}x the same objective built station by "
          f"station ({t_loop:.2f} s), the same optimum |")
    data["maneuver"] = {"kind": "route"}
    data["route"]["routes"] = [dict(data["route"]["routes"][0], share=1.0)]
    data["route"].pop("load_cases")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "kind_route.yaml"
        path.write_text(yaml.safe_dump(data))
        t_kind, (res_kind, n_kind) = median(lambda: kind_route(path), args.repeats)
    print(f"| under kind route: the core study on the same road (laden, its equivalent stations), load + build + IPOPT "
          f"| - | {t_kind:.2f} s over {n_kind} stations ({res_kind.status}), s_front2 = {res_kind.x[0]:.6f} |")


if __name__ == "__main__":
    from _record import record

    record("route_duty_cycle", main)  # prints, and writes the figures into docs/performance.md
