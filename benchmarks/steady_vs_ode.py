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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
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
    print(f"steady state vs step-response ODE: {vehicle.name}, step steer {math.degrees(DELTA):g} deg, "
          f"speeds {', '.join(map(str, SPEEDS_KMH))} km/h; accuracy target {TARGET:g} relative on every slip angle; "
          f"median of {args.repeats} runs")
    print("max rel err: against numpy.linalg.solve(A, -b delta) for the steady state, against the steady state for the ODE")
    print(f"{'route':44s} {'rtol':>8s} {'f evals':>8s} {'max rel err':>12s} {'time [s]':>10s} {'x steady':>10s}")
    print(f"{'steady state, models.steady_state.evaluate':44s} {'-':>8s} {'-':>8s} {err0:12.1e} {t_eval:10.3g} {1:10.1f}")
    print(f"{'steady state, prebuilt casadi Function':44s} {'-':>8s} {'-':>8s} {err0:12.1e} {t_fun:10.3g} {t_fun / t_eval:10.2f}")
    for method in ("RK45", "LSODA", "Radau"):
        for k in range(3, 13):
            rtol = 10.0 ** -k
            alphas, nfev = ode_slip_angles(A_list, b_list, x, s, speeds, rtol, method)
            err = float(np.max(np.abs(alphas - steady) / np.abs(steady)))
            if err < TARGET:
                break
        t_ode, _ = median_time(lambda: ode_slip_angles(A_list, b_list, x, s, speeds, rtol, method), args.repeats)
        label = f"solve_ivp {method} to steady state"
        print(f"{label:44s} {rtol:8.0e} {nfev:8d} {err:12.1e} {t_ode:10.3g} {t_ode / t_eval:10.0f}"
              + ("" if err < TARGET else "  (target not reached)"))


if __name__ == "__main__":
    main()
