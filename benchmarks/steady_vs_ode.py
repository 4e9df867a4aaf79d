"""The steady-state solve against integrating the step response to steady state (scipy solve_ivp),
at equal accuracy, side by side in one run (medians of several runs).

    python benchmarks/steady_vs_ode.py [--repeats R]

What an ODE-based vehicle tool does: integrate z' = A z + b delta (z = (beta, yaw rate), the
model's ``state_matrix`` and ``steer_input_vector``) from rest under a step steer until the
transient has died out, then read the slip angles. The steady-state route solves A z = -b delta
in closed form (``models.steady_state.evaluate``). The ODE's rtol is tightened (by factors of
10) until its final slip angles match the steady state's to 1e-6 relative at every speed and
axle; integration runs to t = 20 / min|Re(lambda)| (transient down by e^-20).
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from models.presets import heavy_passenger_vehicle  # noqa: E402
from models.single_track import state_matrix, steer_input_vector  # noqa: E402
from models.steady_state import evaluate, model_function  # noqa: E402

TARGET = 1e-6
SPEEDS_KMH = (20, 40, 60, 80, 100)
DELTA = math.radians(1.0)


def median_time(fn, repeats, inner=1):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(inner):
            out = fn()
        times.append((time.perf_counter() - t) / inner)
    return statistics.median(times), out


def ode_slip_angles(A_list, b_list, x, s, speeds, rtol, method):
    alphas, nfev = [], 0
    for A, b, v in zip(A_list, b_list, speeds):
        t_end = 20.0 / np.min(np.abs(np.linalg.eigvals(A).real))
        sol = solve_ivp(lambda t, z: A @ z + b * DELTA, (0.0, t_end), np.zeros(2), method=method,
                        rtol=rtol, atol=rtol * 1e-3)
        beta, omega = sol.y[:, -1]
        alphas.append(beta + x * omega / v - s * DELTA)
        nfev += sol.nfev
    return np.array(alphas), nfev


def batched_route(vehicle, p):
    """(V (n x 1) speeds, deltas (n,)) -> slip angles (n x n_axles): casadi's C of the steady state, compiled once."""
    from optim.sweep._compiled import CompiledFunction

    v, delta = ca.SX.sym("v", 1), ca.SX.sym("delta")
    f = model_function(vehicle.n_axles, "step_steer")
    out = f.call({"x": p.x, "cornering_stiffness": p.cornering_stiffness, "steer_gain": p.steer, "load": p.load,
                  "mass": p.mass, "yaw_inertia": p.yaw_inertia, "reference_load": p.reference_load, "speed": v,
                  "value": delta, "abrasion": 1.0, "distance": 1.0})
    return CompiledFunction(ca.Function("steady_slip", [v, delta], [ca.vec(out["slip_angles"])]))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--batch", type=int, default=1_000_000, help="steady-state points per call of the batched route")
    args = ap.parse_args(argv)
    vehicle = heavy_passenger_vehicle()
    p = vehicle.params()
    speeds = [v / 3.6 for v in SPEEDS_KMH]
    x = np.array(p.x).ravel()
    s = np.array(p.steer).ravel()

    # steady state: the model's own evaluate (builds the speed map each call) and a prebuilt Function
    t_eval, res = median_time(lambda: evaluate(p, "step_steer", DELTA, speeds), args.repeats, inner=200)
    steady = np.array(res["slip_angles"]).T  # n_speeds x n_axles
    f = model_function(vehicle.n_axles, "step_steer").map(len(speeds))
    fargs = [p.x, p.cornering_stiffness, p.steer, p.load, p.mass, p.yaw_inertia, p.reference_load,
             ca.DM(speeds).T, DELTA, 1.0, 1.0]
    t_fun, _ = median_time(lambda: f(*fargs), args.repeats, inner=200)

    A_list = [np.array(ca.DM(state_matrix(p, v))) for v in speeds]
    b_list = [np.array(ca.DM(steer_input_vector(p, v))).ravel() for v in speeds]
    # the closed form against numpy's linear solve of A z = -b delta (independent check of the reference)
    exact = []
    for A, b, v in zip(A_list, b_list, speeds):
        beta, omega = np.linalg.solve(A, -b * DELTA)
        exact.append(beta + x * omega / v - s * DELTA)
    err0 = float(np.max(np.abs(steady - np.array(exact)) / np.abs(np.array(exact))))
    print(f"# Steady state against the step-response ODE: {vehicle.name}")
    print()
    print(f"Step steer {math.degrees(DELTA):g} deg, speeds {', '.join(map(str, SPEEDS_KMH))} km/h; accuracy target "
          f"{TARGET:g} relative on every slip angle; median of {args.repeats} runs; {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.2f}. Max rel err: against numpy.linalg.solve(A, -b delta) for the steady state, "
          "against the steady state for the ODE.")
    print()
    rows = [("steady state, models.steady_state.evaluate (builds the speed map per call)", "-", "-", err0, t_eval, 1.0, ""),
            ("steady state, prebuilt casadi Function", "-", "-", err0, t_fun, t_fun / t_eval, "")]
    # the batched compiled route (what sweeps use): casadi's C of the steady state, one call for many points
    batched = batched_route(vehicle, p)
    n_batch = args.batch
    V = np.tile(np.asarray(speeds), n_batch // len(speeds) + 1)[:n_batch, None]
    t_batch, Yb = median_time(lambda: batched(V, np.full(n_batch, DELTA)), args.repeats)
    err_b = float(np.max(np.abs(Yb[:len(speeds)] - np.array(exact)) / np.abs(np.array(exact))))
    per_point_batch = t_batch / n_batch
    lsoda = None
    for method in ("RK45", "LSODA", "Radau"):
        for k in range(3, 13):
            rtol = 10.0 ** -k
            alphas, nfev = ode_slip_angles(A_list, b_list, x, s, speeds, rtol, method)
            err = float(np.max(np.abs(alphas - steady) / np.abs(steady)))
            if err < TARGET:
                break
        t_ode, _ = median_time(lambda: ode_slip_angles(A_list, b_list, x, s, speeds, rtol, method), args.repeats)
        label = f"solve_ivp {method} to steady state"
        rows.append((label, f"{rtol:.0e}", str(nfev), err, t_ode, t_ode / t_eval, ""
                     if err < TARGET else " (target not reached)"))
        if method == "LSODA":
            lsoda = (t_ode / len(speeds), err)
    rows.append((f"steady state, batched compiled C ({n_batch} points per call)", "-", "-", err_b,
                 t_batch * len(speeds) / n_batch, t_batch * len(speeds) / n_batch / t_eval, ""))
    print("| route | rtol | f evals | max rel err | time for the 5 speeds [s] | x steady-state evaluate |")
    print("|---|---|---|---|---|---|")
    for label, rtol_s, nfev_s, err, t, ratio, note in rows:
        print(f"| {label}{note} | {rtol_s} | {nfev_s} | {err:.1e} | {t:.3g} | {ratio:.3g} |")
    if lsoda is not None:
        print()
        print(f"Per steady-state point at equal accuracy (LSODA within {TARGET:g}, {lsoda[1]:.1e}; batched C {err_b:.1e}): "
              f"LSODA {lsoda[0]:.3g} s, batched compiled C {per_point_batch:.3g} s: the batched route is "
              f"**{lsoda[0] / per_point_batch:.3g}x** faster than LSODA "
              f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, load average {os.getloadavg()[0]:.2f}).")


if __name__ == "__main__":
    from _record import record

    record("steady_vs_ode", main)  # prints, and writes the figures into docs/performance.md
