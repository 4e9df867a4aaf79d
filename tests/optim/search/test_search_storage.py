"""The search's journal file: every operation reaches the file at once, fsync once per finished trial."""
from __future__ import annotations

import json
import os

import optuna
from optuna.trial import TrialState

from optim.search._storage import open_storage

STUDY_OPS = {0, 1, 2, 3}  # optuna's JournalOperation: create/delete study, study user/system attribute
SET_STATE = 6


def test_fsync_once_per_finished_trial_and_study_operation(tmp_path, monkeypatch):
    journal = tmp_path / "optuna.journal"
    synced = []
    real = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(fd), real(fd)))
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    study = optuna.create_study(study_name="s", storage=open_storage(str(journal)))
    study.set_user_attr("fingerprint", "x")

    def objective(trial):
        trial.set_user_attr("worker", "w")
        x = trial.suggest_float("x", -1, 1)
        y = trial.suggest_float("y", -1, 1)
        if x > 0.8:
            raise optuna.TrialPruned()
        return x * x + y * y

    study.optimize(objective, n_trials=12)
    logs = [json.loads(line) for line in journal.read_text().splitlines()]
    finished = sum(1 for log in logs if log["op_code"] == SET_STATE and TrialState(log["state"]).is_finished())
    study_level = sum(1 for log in logs if log["op_code"] in STUDY_OPS)
    assert finished == 12
    assert len(synced) == finished + study_level  # not one per line
    assert len(logs) >= 5 * 12  # create, attribute, two params, state: each its own line, unsynced


def test_an_unfinished_trial_is_in_the_file_for_other_processes(tmp_path):
    journal = str(tmp_path / "optuna.journal")
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    study = optuna.create_study(study_name="s", storage=open_storage(journal))
    seen = {}

    def objective(trial):
        trial.set_user_attr("worker", "w")
        trial.suggest_float("x", 0.25, 0.25 + 1e-9)
        other = optuna.load_study(study_name="s", storage=open_storage(journal))  # a separate reader of the file
        (t,) = other.get_trials(deepcopy=False)
        seen.update(state=t.state, params=dict(t.params), attrs=dict(t.user_attrs))
        return 0.0

    study.optimize(objective, n_trials=1)
    assert seen["state"] == TrialState.RUNNING
    assert abs(seen["params"]["x"] - 0.25) < 1e-8 and seen["attrs"] == {"worker": "w"}


def test_the_journal_operation_codes_are_optunas(tmp_path):
    """The codes the durable backend tells trial operations by are those optuna writes (read back by what each line holds)."""
    from optim.search import _storage as storage

    journal = tmp_path / "optuna.journal"
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    study = optuna.create_study(study_name="s", storage=open_storage(str(journal)))

    def objective(trial):
        trial.set_user_attr("worker", "w")
        trial.report(1.0, 0)
        trial.storage.set_trial_system_attr(trial._trial_id, "k", 1)
        return trial.suggest_float("x", 0, 1)

    study.optimize(objective, n_trials=1)
    by_content = {"datetime_start": storage.CREATE_TRIAL, "param_name": storage.SET_TRIAL_PARAM,
                  "state": storage.SET_TRIAL_STATE_VALUES, "intermediate_value": storage.SET_TRIAL_INTERMEDIATE_VALUE,
                  "user_attr": storage.SET_TRIAL_USER_ATTR, "system_attr": storage.SET_TRIAL_SYSTEM_ATTR}
    logs = [json.loads(line) for line in journal.read_text().splitlines()]
    seen = {}
    for log in logs:
        for key, code in by_content.items():
            if key in log and "trial_id" in log or key == "datetime_start" and key in log:
                seen[key] = log["op_code"]
                assert log["op_code"] == code, (key, log)
    assert set(seen) == set(by_content)
    assert storage.TRIAL_OPS == set(by_content.values()) - {storage.SET_TRIAL_STATE_VALUES}
