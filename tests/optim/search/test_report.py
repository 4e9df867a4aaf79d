"""The search's report text says what its typed fields hold: the trials by how they ended, why the
search stopped, what a resume found, and whether the candidates agree.

Truth: the sentences written out by hand for hand-made fields.
"""
from __future__ import annotations

from optim.search import _report as report
from optim.search._sections import Agreement, Resume, Settings, TrialCounts

SETTINGS = Settings(trials=200, timeout=None, sampler="tpe", multistart=8, spread="sobol", polish=0, seed=None, workers=2)


def test_the_trials_line_names_only_the_kinds_that_occurred():
    counts = TrialCounts(complete=10, feasible=7, infeasible=3, failed=0, interrupted=2, reruns=1, surplus=0, running=0,
                         waiting=0)
    assert report.trials_line(counts) == ("Trials: 7 feasible, 3 breaking a handling constraint, 2 interrupted (FAIL, not "
                                          "counted; re-run with their parameters: 1 completed).")


def test_the_settings_line_gives_the_seed_workers_and_polish_as_run():
    assert report.settings_line(SETTINGS, 180, "search/optuna.journal", 0) == (
        "optuna `tpe` sampler, 180 COMPLETE trials of 200 asked (seed none, 2 worker processes, storage "
        "`search/optuna.journal`); IPOPT from 8 sobol starts and polishing the 0 best trials.")


def test_a_search_short_of_its_count_says_why_it_stopped():
    assert report.stopped_line(SETTINGS, 180) == ("The search stopped at 180 of 200 trials: too many designs without an answer "
                                                  "or the grid sampler's grid ended it (`--resume` continues it).")
    timed = Settings(200, 60.0, "tpe", 8, "sobol", 3, 1, 1)
    assert "the timeout of 60 s ended it" in report.stopped_line(timed, 180)


def test_a_resume_says_what_it_reclaimed():
    r = Resume(resumed=True, stored_trials=40, journal_bytes_cut=0, marked_failed=[38, 39], enqueued=[12, 38, 39])
    assert report.resumed_line(r) == ("Resumed a stored study of 40 trials: 2 left RUNNING by the interrupted run marked "
                                      "FAIL, 3 interrupted trials enqueued again with their parameters.")


def test_disagreement_lists_each_issue_and_warns_when_the_core_is_not_best():
    a = Agreement(tolerance=1e-6, agree=False, issues=["IPOPT from the baseline differs"], core_is_best=False)
    lines = report.agreement_lines(a, grid=True)
    assert lines[2:] == ["**They disagree beyond the tolerance:**", "- IPOPT from the baseline differs", "",
                         "The core's optimum (IPOPT from the baseline) is **not** the best design found; use the "
                         "reported optimum above."]
    agree = report.agreement_lines(Agreement(1e-6, True, [], True), grid=False)
    assert agree[2:] == ["**All agree**: no IPOPT start, optuna trial or point of the dense Sobol sample found a better "
                         "design than the reported optimum (beyond 1e-06 relative)."]
