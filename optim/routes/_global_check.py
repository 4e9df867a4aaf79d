"""A global check of the duty-cycle optimum: optuna's TPE over the design bounds, then IPOPT from its best trial.

IPOPT (from one start, or a Sobol multistart) finds a local optimum of the duty-cycle objective. The
objective is a casadi function of the design, so a global sampler can evaluate it directly: a small
multivariate TPE run (optuna, in memory, seeded; the study's constraints reach it as each trial's
constraint value, <= 0 feasible: ``optim.search._samplers``' TPE), then one IPOPT polish from its best feasible trial. If the polished
point beats IPOPT's optimum by more than ``REL_TOL``, the two disagree and the report says so.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, cast

import casadi as ca
import numpy as np
import optuna

from optim.routes._duty import solve
from optim.search import _samplers as samplers

if TYPE_CHECKING:
    from collections.abc import Sequence

    from optim.routes._duty import DutyProblem
    from optim.schema import SolverSpec

REL_TOL = 1e-3  # relative objective gap above which the polished TPE point beats IPOPT's optimum


def violation_function(prob: DutyProblem) -> ca.Function:
    """Largest violation of the study's constraints at a design (0 when there are none)."""
    parts = [ca.DM(0.0)]
    for expr, lo, hi, _ in prob.constraints:
        if np.isfinite(lo):
            parts.append(lo - expr)
        if np.isfinite(hi):
            parts.append(expr - hi)
    return ca.Function("duty_violation", [prob.d], [ca.mmax(ca.vertcat(*parts))])


def tpe_check(prob: DutyProblem, ipopt: dict, trials: int, seed: int, options: SolverSpec | None = None,
              labels: Sequence[str] | None = None) -> dict:
    """TPE for ``trials`` trials, IPOPT from its best; compared with IPOPT's result ``ipopt``."""

    f, viol = prob.functions()[0], violation_function(prob)
    names = list(labels) if labels else [f"x{i}" for i in range(len(prob.lower))]

    def objective(trial: optuna.Trial) -> float:
        x = np.array([trial.suggest_float(n, lo, hi) for n, lo, hi in zip(names, prob.lower, prob.upper)])
        violation = float(viol(x))
        trial.set_constraint("max_violation", violation)  # optuna: feasible when <= 0 (TPE uses it)
        trial.set_user_attr("violation", violation)
        return float(f(x))

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="minimize", sampler=samplers.tpe(dict(zip(names, zip(prob.lower, prob.upper))), seed, trials))
    study.optimize(objective, n_trials=trials)
    done = [t for t in study.trials if t.value is not None and np.isfinite(t.value)]
    feasible = [t for t in done if t.user_attrs["violation"] <= 0.0]
    # every trial of done has a value (the filter above): float, as objective returns
    best = min(feasible or done, key=lambda t: cast(float, t.value))
    x_best = np.array([best.params[n] for n in names])
    polish = solve(prob, options, x0=x_best)
    gap = (ipopt["objective"] - polish["objective"]) / abs(ipopt["objective"]) if ipopt["objective"] else 0.0
    agrees = not (polish["success"] and gap > REL_TOL)
    return {
        "sampler": "tpe", "trials": trials, "seed": seed, "feasible_trials": len(feasible),
        "best_trial": {"x": x_best.tolist(), "objective": float(cast(float, best.value)), "feasible": bool(feasible)},
        "polish": {k: polish[k] for k in ("x", "objective", "status", "success", "iterations")},
        "ipopt_objective": float(ipopt["objective"]),
        "relative_gap": float(gap),  # > 0: the polished TPE point is lower than IPOPT's optimum
        "design_distance": float(np.linalg.norm(np.asarray(polish["x"]) - np.asarray(ipopt["x"]))),
        "agrees": bool(agrees), "tolerance": REL_TOL,
    }
