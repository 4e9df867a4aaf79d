"""Numeric evaluation of one design: the per-speed, per-axle results of results.json."""
from __future__ import annotations

from dataclasses import fields, replace
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models import roll as roll_model
from models.axles import on_tyre_model
from models.handling import equivalent_wheelbase, handling_summary, understeer_gradient
from models.kinematics import wheel_labels
from models.nonlinear import friction_limit
from models.steady_state import vehicle_outputs
from optim.core._design import design_params, vehicle_at
from optim.study import steady_state_problem

if TYPE_CHECKING:

    from models.vehicle import Vehicle, VehicleParams
    from optim.problem import Problem
    from optim.study import Maneuver


def evaluate_design(problem: Problem, d: list[float] | np.ndarray, friction: bool = True) -> dict:
    """Steady-state results of design ``d`` (SI), in results.json's layout.

    Per-speed lists: ``steer``, ``beta``, ``yaw_rate``, ``lateral_acceleration``;
    per-speed-per-axle lists (n_speeds x n_axles): ``slip_angles``,
    ``lateral_forces``, ``wear``; ``axle_wear``: each axle's speed-weighted
    wear sum; ``friction_work`` (-F alpha [J/m], n_speeds x n_axles) and ``axle_friction_work`` (its
    speed-weighted sum per axle); ``objective``; ``handling``; with ``friction`` also the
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
    work = -np.array(res["lateral_forces"]) * np.array(res["slip_angles"])  # J/m per axle, not load-weighted
    out["friction_work"] = work.T.tolist()  # n_speeds x n_axles
    out["axle_friction_work"] = (work @ weights).tolist()
    out["axles"] = list(problem.study.vehicle.axle_names)  # names the per-axle lists' columns
    out["objective"] = float(problem.objective_function()(d))
    p = design_params(problem.study.vehicle, problem.variables, d)
    out["handling"] = handling_summary(_numeric(p), problem.maneuver.speeds)
    vehicle = problem.study.vehicle
    if vehicle.tyre_setup().exact:  # the traction that holds the turn, and its friction work (and the twins' scrub)
        out["kinematics"] = "exact"
        out["model"] = vehicle.model
        for key in ("longitudinal_forces", "longitudinal_work"):
            out[key] = np.array(res[key]).T.tolist()
    if vehicle.model == "two_track":  # per wheel station, per speed (n_speeds x n_wheels)

        out["wheels"] = wheel_labels(vehicle.tyre_setup(), vehicle.axle_names)
        for key in ("wheel_slip_angles", "wheel_lateral_forces", "wheel_wear"):
            out[key] = np.array(res[key]).T.tolist()
    if friction:
        out.update(friction_fields(problem, d, res))
    return out


def operating_point_handling(vehicle: Vehicle, m: Maneuver) -> dict:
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


def friction_fields(problem: Problem, d: np.ndarray, res: dict[str, ca.DM]) -> dict:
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
    limits: list[float | None] = []
    reasons = []
    paper_mode = setup.all_linear and not setup.has_friction and vehicle.cg_height <= 0
    cache = {}
    for j, V in enumerate(m.speeds):
        omega = float(num["yaw_rate"][0, j])
        R = m.radius if m.kind == "fixed_path" else (V / omega if omega else None)
        if paper_mode or R is None:
            limits.append(None)
            reasons.append(None)
            continue
        key = round(abs(R), 9)
        if key not in cache:
            cache[key] = friction_limit(vehicle, abs(R))
        lim = cache[key]["lateral_acceleration"]
        limits.append(lim if np.isfinite(lim) else None)
        reasons.append(cache[key]["reason"] if np.isfinite(lim) else None)
    out["friction_limit_lateral_acceleration"] = limits
    if setup.roll is not None:
        out["friction_limit_reason"] = reasons
        out.update(roll_fields(vehicle, res["lateral_acceleration"], limits, reasons))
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


def roll_fields(vehicle: Vehicle, lateral_acceleration: ca.DM, limits: list[float | None], reasons: list[str | None]) -> dict:
    """The static roll model's results of a vehicle at its lateral accelerations (``models.roll``):
    ``roll_angle`` [rad] per speed, ``axle_load_transfer`` [N, n_speeds x n_axles: the load each axle
    moves from its inner to its outer side], ``roll_angle_within_range`` (the small-angle model's
    |phi| <= ``models.roll.ROLL_ANGLE_RANGE``) and ``rollover``: the static rollover threshold ``srt``
    [g], the roll angle there [rad], the order the axles lift in, and which limit binds the friction
    limit (``rollover`` or ``saturation``: the lower one, at the tightest of the speeds' paths)."""

    roll = vehicle.roll_setup()
    if roll is None:
        raise ValueError("roll results need the static roll model (vehicle.load_transfer: roll)")
    loads = [a.load for a in vehicle.axles]
    f = roll_model.state_function(roll)
    transfer, angle = [], []
    for a_y in np.array(lateral_acceleration, float).ravel():
        t, phi, _ = f(loads, vehicle.mass, a_y)
        transfer.append(np.array(t, float).ravel().tolist())
        angle.append(float(phi))
    r = roll_model.rollover(loads, vehicle.mass, roll)
    known = [(lim, why) for lim, why in zip(limits, reasons) if lim is not None]
    binding = None
    if known:
        binding = "rollover" if min(known)[1] in ("rollover", "wheel_lift") else "saturation"
    return {"roll_angle": angle, "axle_load_transfer": transfer,
            "roll_angle_within_range": [abs(x) <= roll_model.ROLL_ANGLE_RANGE for x in angle],
            "rollover": {"srt": float(r.srt_g), "roll_angle_at_srt": float(r.roll_angle), "binding": binding,
                         # the SRT's roll angle within the small-angle model's range (else the SRT is an estimate)
                         "roll_angle_within_range": bool(abs(r.roll_angle) <= roll_model.ROLL_ANGLE_RANGE),
                         "roll_angle_range": roll_model.ROLL_ANGLE_RANGE,
                         "lift_order": [vehicle.axles[i].name for i in r.lift_order],
                         "lift_lateral_acceleration": [float(a) for a in r.lift_acceleration], "reason": r.reason}}


def _numeric(p: VehicleParams) -> VehicleParams:

    return replace(p, **{f.name: ca.DM(ca.evalf(getattr(p, f.name))) for f in fields(p) if getattr(p, f.name) is not None})
