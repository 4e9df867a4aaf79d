"""The search's trials read back: every trial counted once by how it ended, the history of those that
finished or failed, and the trials the polish starts from.

Truth: a hand-made optuna study whose trials' states, values and constraints are set in the test.
"""
from __future__ import annotations

import math

import optuna
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState, create_trial

from optim.search._engine import polish_from
from optim.search._sections import Trial, TrialCounts
from optim.search._trials import trial_table


def hand_made_study() -> optuna.Study:
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    study = optuna.create_study(storage=optuna.storages.InMemoryStorage())
    dist = {"s": FloatDistribution(0.0, 1.0)}

    def add(state: TrialState, s: float, value: float | None = None, violation: float = -1.0, **attrs: object) -> None:
        study.add_trial(create_trial(state=state, params={"s": s}, distributions=dist, value=value, user_attrs=attrs,
                                     constraints={"max_violation": violation} if value is not None else None))

    add(TrialState.COMPLETE, 0.1, 3.0)                                           # 0 feasible
    add(TrialState.COMPLETE, 0.2, 1.0, violation=0.5, violated="srt")            # 1 breaks a constraint
    add(TrialState.FAIL, 0.3, failure_reason="no steady state at 100 km/h")      # 2 failed
    add(TrialState.FAIL, 0.4)                                                    # 3 interrupted
    add(TrialState.COMPLETE, 0.4, 2.0, rerun_of=3)                               # 4 its re-run, feasible
    add(TrialState.PRUNED, 0.5)                                                  # 5 surplus
    add(TrialState.COMPLETE, 0.1, 3.0)                                           # 6 the same design as 0
    study.enqueue_trial({"s": 0.6})                                              # 7 waiting
    return study


def test_every_trial_is_counted_by_how_it_ended():
    _, counts = trial_table(hand_made_study(), ["s"])
    assert counts == TrialCounts(complete=4, feasible=3, infeasible=1, failed=1, interrupted=1, reruns=1, surplus=1,
                                 running=0, waiting=1)


def test_the_history_holds_the_finished_and_failed_trials():
    rows, _ = trial_table(hand_made_study(), ["s"])
    assert [r.number for r in rows] == [0, 1, 2, 3, 4, 6]
    by = {r.number: r for r in rows}
    assert by[1].feasible is False and by[1].max_violation == 0.5 and by[1].violated == "srt"
    assert by[2].reason == "no steady state at 100 km/h" and math.isnan(by[2].value) and by[2].max_violation is None
    assert by[3].reason == "interrupted" and by[3].state == "FAIL"
    assert by[4].rerun_of == 3 and by[4].feasible and by[4].value == 2.0


def test_the_polish_starts_from_the_best_feasible_trials_at_distinct_designs():
    rows, _ = trial_table(hand_made_study(), ["s"])
    assert [t.number for t in polish_from(rows, ["s"], 3)] == [4, 0]  # 1 is infeasible, 6 repeats 0's design
    assert [t.number for t in polish_from(rows, ["s"], 1)] == [4]
    assert polish_from(rows, ["s"], 0) == []  # polish: 0 polishes nothing


def test_a_trial_row_reads_back_from_results_json():
    rows, _ = trial_table(hand_made_study(), ["s"])
    assert [Trial.from_dict(r.to_dict()) == r for r in rows if r.state == "COMPLETE"] == [True] * 4
