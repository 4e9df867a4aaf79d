"""Many constraint values given to optuna as one (``optim.analyses.pareto._constraint``): optuna's samplers decide
alike, and the Pareto search asks and keeps the same trials as with one constraint per row."""
import numpy as np
import optuna
import pytest
from optuna.distributions import FloatDistribution
from optuna.samplers.nsgaii._constraints_evaluation import _constrained_dominates, _evaluate_penalty
from optuna.study import StudyDirection
from optuna.trial import TrialState, create_trial

from optim.analyses.pareto._constraint import one_value
from optim.analyses.pareto._engine import pareto_functions, search
from optim.problem import build_problem
from optim.study import Constraint
from tests.optim.analyses.pareto.test_engine import hpv_study

DIRECTIONS = [StudyDirection.MINIMIZE, StudyDirection.MINIMIZE]


def trial(values, constraints):
    return create_trial(values=list(values), system_attrs={f"constraints:{k}": float(c) for k, c in constraints.items()})


def test_feasibility_violation_and_domination_are_those_of_every_row():
    rng = np.random.default_rng(5)
    for _ in range(400):
        rows = [rng.choice([-1.0, 0.0, 1.0]) * rng.random(7) ** 3 for _ in range(2)]
        values = [rng.integers(0, 3, 2).astype(float) for _ in range(2)]  # ties: domination by constraints decides
        many = [trial(v, {f"row{i}": c for i, c in enumerate(r)}) for v, r in zip(values, rows)]
        one = [trial(v, {"violation": one_value(r)}) for v, r in zip(values, rows)]
        for a, b in ((0, 1), (1, 0)):
            assert _constrained_dominates(many[a], many[b], DIRECTIONS) == _constrained_dominates(one[a], one[b], DIRECTIONS)
        assert np.array_equal(_evaluate_penalty(many), _evaluate_penalty(one))  # the same floats
        assert [all(c <= 0 for c in t.constraints.values()) for t in many] == [one_value(r) <= 0 for r in rows]


def reference_search(problem, handling, speed, trials, sampler, seed, enqueue):
    """optuna given one constraint per row of g (what the Pareto search gave before)."""
    funcs = pareto_functions(problem, handling, speed)
    labels = [v.label for v in problem.variables]
    dists = {lab: FloatDistribution(*v.bounds) for lab, v in zip(labels, problem.variables)}
    from optim.analyses.pareto._engine import make_sampler

    st = optuna.create_study(directions=["minimize", "minimize"], sampler=make_sampler(sampler, seed, len(labels)))
    for d in enqueue:
        st.enqueue_trial({lab: float(np.clip(x, *v.bounds)) for lab, x, v in zip(labels, d, problem.variables)})
    for _ in range(trials):
        t = st.ask(dists)
        wear, change, g, _ = (np.array(v, float).ravel() for v in funcs.f(np.array([t.params[lab] for lab in labels])))
        if not (np.isfinite(wear[0]) and np.isfinite(change[0]) and np.all(np.isfinite(g))):
            st.tell(t, state=TrialState.FAIL)
            continue
        for lab, gi in zip(funcs.labels, funcs.violations(g)):
            t.set_constraint(lab, float(gi))
        st.tell(t, [float(wear[0]), abs(float(change[0]))])
    return st


@pytest.mark.parametrize("sampler", ["nsga2", "motpe"])
def test_the_pareto_search_asks_and_keeps_the_same_trials(sampler):
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    problem = build_problem(hpv_study(constraints=[Constraint("understeer_gradient", max_rel_change=0.02)], bounds=(0.3, 1.5)))
    args = (problem, "understeer_gradient_change", None, 60, sampler, 3, [problem.baseline])
    st, _ = search(*args, progress=False)
    ref = reference_search(*args)
    assert [t.params for t in st.trials] == [t.params for t in ref.trials]
    assert [t.values for t in st.trials] == [t.values for t in ref.trials]
    assert sorted(t.number for t in st.best_trials) == sorted(t.number for t in ref.best_trials)
    infeasible = [t for t in ref.trials if any(c > 0 for c in t.constraints.values())]
    assert infeasible and len(infeasible) < len(ref.trials)  # the constraint binds: domination by violation is exercised
