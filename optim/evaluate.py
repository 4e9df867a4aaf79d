"""Numeric evaluation of one design: the per-speed, per-axle results of results.json."""
from __future__ import annotations

from dataclasses import fields, replace

import casadi as ca
import numpy as np

from models.axles import on_tyre_model
from models.handling import equivalent_wheelbase, handling_summary, understeer_gradient
from models.nonlinear import friction_limit
from models.steady_state import vehicle_outputs
from optim.design import design_params, vehicle_at
from optim.study import steady_state_problem


def evaluate_design(problem, d, friction: bool = True) -> dict:
    """Steady-state results of design ``d`` (SI), in results.json's layout.

    Per-speed lists: ``steer``, ``beta``, ``yaw_rate``, ``lateral_acceleration``;
    per-speed-per-axle lists (n_speeds x n_axles): ``slip_angles``,
    ``lateral_forces``, ``wear``; ``axle_wear``: each axle's speed-weighted
    wear sum; ``objective``; ``handling``; with ``friction`` also the
    ``friction_fields`` (friction limits, tyre loads, the linear model's
    validity: most of the time of an evaluation, so callers that only need wear
    and handling, the comparison rows, skip them).
    """
    d = np.asarray(d, float)
    res = problem.outputs_function().call({"d": d})
    out = {}
    for key in ("steer", "beta", "yaw_rate", "lateral_acceleration"):
        out[key] = np.array(res[key]).ravel().tolist()
    for key in ("slip_angles", "lateral_forces", "wear"):
        out[key] = np.array(res[key]).T.tolist()  # n_speeds x n_axles
    weights = np.array(problem.study.objective.speed_weights)
    out["axle_wear"] = (np.array(res["wear"]) @ weights).tolist()
    out["objective"] = float(problem.objective_function()(d))
    p = design_params(problem.study.vehicle, problem.variables, d)
    out["handling"] = handling_summary(_numeric(p), problem.maneuver.speeds)
    if friction:
        out.update(friction_fields(problem, d, res))
    return out


def operating_point_handling(vehicle, m) -> dict:
    """Understeer gradient and equivalent wheelbase per speed with each axle's local stiffness -dF/dalpha."""

    o = vehicle_outputs(vehicle, m.kind, m.value, m.speeds, m.abrasion, m.distance)
    p = vehicle.params()
    K, L = [], []
    for j in range(len(m.speeds)):
        pj = replace(p, cornering_stiffness=ca.DM(o["local_stiffness"][:, j]))
        K.append(float(understeer_gradient(pj)))
        L.append(float(equivalent_wheelbase(pj)))
    return {"understeer_gradient": K, "equivalent_wheelbase": L, "local_stiffness": o["local_stiffness"].T.tolist()}


VALIDITY_FLAG = 0.05  # the linear model's wear differs from the saturating tyre's by more than this: flagged


def friction_fields(problem, d, res) -> dict:
    """Per speed: friction use, tyre loads, friction limit, steady-state flag and the linear model's validity."""

    m = problem.maneuver
    vehicle = vehicle_at(problem.study.vehicle, problem.variables, d) if problem.variables else problem.study.vehicle
    num = {k: np.array(res[k], float) for k in ("residual", "existence_margin", "lift_margin", "friction_utilisation",
                                                  "tyre_loads_outer", "tyre_loads_inner", "yaw_rate")}
    n_speeds = len(m.speeds)
    setup = vehicle.tyre_setup()
    out = {"friction_utilisation": num["friction_utilisation"].ravel().tolist() if setup.has_friction or not setup.all_linear else None,
           "tyre_loads": [[{"outer": float(num["tyre_loads_outer"][i, j]), "inner": float(num["tyre_loads_inner"][i, j])}
                           for i in range(vehicle.n_axles)] for j in range(n_speeds)]}
    if not setup.all_linear:  # handling as the linearisation at each operating point (loads held)
        out["handling_at_operating_point"] = operating_point_handling(vehicle, m)
    reasons = [steady_state_problem(num, j) for j in range(n_speeds)]
    out["steady_state"] = [r is None for r in reasons]
    out["steady_state_reason"] = reasons
    limits = []
    paper_mode = setup.all_linear and not setup.has_friction and vehicle.cg_height <= 0
    cache = {}
    for j, V in enumerate(m.speeds):
        omega = float(num["yaw_rate"][0, j])
        R = m.radius if m.kind == "fixed_path" else (V / omega if omega else None)
        if paper_mode or R is None:
            limits.append(None)
            continue
        key = round(abs(R), 9)
        if key not in cache:
            cache[key] = friction_limit(vehicle, abs(R))["lateral_acceleration"]
        limits.append(cache[key] if np.isfinite(cache[key]) else None)
    out["friction_limit_lateral_acceleration"] = limits
    # the linear model's validity: its wear against the saturating twin's (the same tyre file's formula)
    try:
        lin, sat = on_tyre_model(vehicle, "linear"), on_tyre_model(vehicle, "magic_formula")
    except ValueError:
        return out  # no tyre file on some axle: nothing to compare with
    w_lin = vehicle_outputs(lin, m.kind, m.value, m.speeds, m.abrasion, m.distance)
    w_sat = vehicle_outputs(sat, m.kind, m.value, m.speeds, m.abrasion, m.distance)
    diff = []
    for j in range(n_speeds):
        ok = steady_state_problem(w_sat, j) is None
        diff.append(float(w_lin["wear"][:, j].sum() / w_sat["wear"][:, j].sum() - 1) if ok else None)
    out["linear_model_wear_difference"] = diff
    out["linear_model_flag"] = [d_ is None or abs(d_) > VALIDITY_FLAG for d_ in diff]
    out["saturating_wear"] = w_sat["wear"].T.tolist()
    out["saturating_friction_utilisation"] = w_sat["friction_utilisation"].ravel().tolist()
    return out


def _numeric(p):

    return replace(p, **{f.name: ca.DM(ca.evalf(getattr(p, f.name))) for f in fields(p)})
