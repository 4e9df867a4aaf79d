"""The search stage against independent evidence, and its storage across kills, workers and servers.

References: a brute-force grid of the 4-axle steering relation computed here
straight from ``models.steady_state.model_function`` (Eq. 11 wear summed
over the speeds by numpy, no ``optim.problem``); trial counts read back from
the optuna storage itself.
"""
from __future__ import annotations

import functools
import json
import os
import signal
import time
from pathlib import Path

import numpy as np
import optuna
import pytest
import yaml
from optuna.trial import TrialState

from models.presets import light_commercial_vehicle
from models.steady_state import PARAM_INPUTS, model_function
from models.vehicle import Axle, Vehicle
from optim import StudyError, run
from optim.rundir import active_staging
from optim.search._storage import open_storage
from tests.optim.sweep.test_resume import VEHICLE
from tests.optim.test_rundir_concurrency import Writer

ROOT = Path(__file__).resolve().parents[3]
SPEEDS_KMH = [20, 40, 60, 80, 100]
RADIUS = 200.0
BOUNDS = (0.3, 1.0)
STUCK = 600  # s: only a stuck run hits this; the kill tests wait on state, however loaded the machine
KILL_TRIALS, KILL_AFTER = 16, 5  # the killed study's trials, and how many have finished when it is killed

NO_TYRE_FILES = VEHICLE.format()  # the heavy vehicle's numbers without tyre files: no tyres stage, only the search
STUDY = """\
study: {name}
{vehicle}maneuver:
  kind: fixed_path
  radius: {radius}
  speeds_kmh: {speeds}
design:
  variables:
    - {{name: steer, axle: front2, bounds: [{lo}, {hi}]}}
objective:
  measure: {measure}
search:
  trials: {trials}
  sampler: {sampler}
  multistart: {multistart}
  polish: {polish}
"""


def write_study(folder: Path, name="steer_search", measure="total", trials=60, sampler="tpe", multistart=4, polish=2,
                vehicle=NO_TYRE_FILES) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(STUDY.format(name=name, vehicle=vehicle, radius=RADIUS, speeds=SPEEDS_KMH, lo=BOUNDS[0], hi=BOUNDS[1],
                                 measure=measure, trials=trials, sampler=sampler, multistart=multistart, polish=polish))
    return path


def brute_force(measure: str, n=20001):
    """Objective on a dense grid of s_2 for the studies' vehicle, from the single-speed model function and numpy alone."""
    s2, wear = _brute_force_wear(n)
    obj = wear.sum(axis=1) if measure == "total" else wear.max(axis=1)
    return s2, obj


@functools.cache
def _brute_force_wear(n: int):
    """Each axle's wear summed over the speeds on the grid of s_2 (one evaluation serves every measure)."""
    spec = yaml.safe_load(NO_TYRE_FILES)["vehicle"]  # the numbers the study files hold, read without the engine
    veh = Vehicle(mass=spec["mass"], yaw_inertia=spec["yaw_inertia"], axles=tuple(Axle(**a) for a in spec["axles"]))
    p = veh.params()
    s2 = np.linspace(*BOUNDS, n)
    f = model_function(veh.n_axles, "fixed_path").map(n)
    wear = np.zeros((n, veh.n_axles))
    for v in np.array(SPEEDS_KMH) / 3.6:
        steer = np.tile(np.array(p.steer).ravel()[:, None], (1, n))
        steer[1, :] = s2
        args = {k: np.tile(np.array(getattr(p, k)), (1, n)) for k in PARAM_INPUTS}
        args["steer_gain"] = steer
        del args["steer"]
        out = f.call({**args, "speed": v, "value": RADIUS, "abrasion": 1.0, "distance": 1.0})
        wear += np.array(out["wear"]).T
    s2.flags.writeable = wear.flags.writeable = False  # shared by the tests: read only
    return s2, wear


def trials_of(journal: Path, name: str):
    return optuna.load_study(study_name=name, storage=open_storage(str(journal))).get_trials(deepcopy=False)


@pytest.mark.parametrize("measure", ["total", "max_axle"])
def test_search_agrees_with_brute_force(tmp_path, measure):
    path = write_study(tmp_path, measure=measure)
    # no figures: the search's figure is drawn and checked on the main study's shared run
    # (tests/optim/reporting/test_figures.py, tests/optim/web/test_report.py); a figure process here is 2.7 s of CPU
    out = run(path, tmp_path / "out", {"seed": 3, "workers": 1, "figures": False}).out
    res = json.loads((out / "results.json").read_text())
    search = res["search"]
    s2, obj = brute_force(measure)
    i = int(np.argmin(obj))
    step = s2[1] - s2[0]
    slope = np.max(np.abs(np.diff(obj))) / step  # N m per unit s2, bounds the grid's error
    best = search["best"]
    f, x = best["objective"], best["design"]["steer[front2]"]
    assert f <= obj[i] * (1 + 1e-9)  # no brute-force point beats the reported optimum
    assert f >= obj[i] - slope * step  # and it is not better than the grid allows
    assert abs(x - s2[i]) <= 2 * step
    for run_ in search["multistart"] + search["polish"]:
        assert run_["fun"] == pytest.approx(f, rel=1e-6)
    assert res["optimum"]["objective"] == pytest.approx(f, rel=1e-6)
    sampled = min(t["value"] for t in search["trials"] if t["feasible"])
    assert f * (1 - 1e-9) <= sampled <= f * (1 + 2e-3)  # 60 TPE trials come close, never below
    assert search["grid"]["best"]["objective"] == pytest.approx(obj[np.argmin(np.abs(s2 - search["grid"]["best"]["design"]["steer[front2]"]))], rel=1e-9)
    assert search["agreement"]["agree"] is True
    assert search["trial_counts"]["complete"] == 60
    assert "## Global search" in (out / "report.md").read_text()


def _python(*args, env=None, err):
    """``python -m optim.run`` in a process of its own session, forked from the test with the engine imported:
    the kill is what is tested, not an interpreter's start-up."""
    return Writer(args, err, env=env, setup=os.setsid)


@pytest.mark.parametrize("workers", [1, 2])
def test_kill_9_and_resume(tmp_path, workers):
    trials = KILL_TRIALS
    # no IPOPT starts: with 2 workers they would be 2 more spawned interpreters, and the journal is what is tested
    path = write_study(tmp_path, name="killed", trials=trials, multistart=0, polish=0)
    out = tmp_path / "out"

    def live_journal():  # a run writes into its staging folder until it publishes (optim.rundir)
        staging = active_staging(out)
        return (staging or out) / "search" / "optuna.journal"

    proc = _python(path, "--out", out, "--seed", 1, "--workers", workers, "--no-figures", env={"OPTIM_SEARCH_TRIAL_DELAY": "0.05", "OPTIM_SEARCH_TRIAL_HOLD": str(KILL_AFTER)},
                   err=tmp_path / "stderr.txt")
    # Waits on the journal's state, never on time: the deadline only ends a run that is stuck. A trial begun once
    # KILL_AFTER are complete is held until the kill (OPTIM_SEARCH_TRIAL_HOLD): the run cannot end first, and the
    # kill finds trials running on every worker that has begun.
    deadline = time.monotonic() + STUCK
    try:
        while time.monotonic() < deadline:  # kill -9 while a trial runs, once KILL_AFTER have finished and every worker has begun
            if proc.poll() is not None:
                pytest.fail(f"the run ended before it could be killed: {proc.stderr()}")
            journal = live_journal()
            if journal.exists() and journal.stat().st_size:
                try:
                    ts = trials_of(journal, "killed")
                except Exception:  # noqa: BLE001 - study not created yet
                    ts = []
                done = sum(t.state == TrialState.COMPLETE for t in ts)
                seen = {t.user_attrs["worker"] for t in ts if "worker" in t.user_attrs}
                if done >= KILL_AFTER and len(seen) == workers and any(t.state == TrialState.RUNNING for t in ts):
                    os.kill(proc.pid, signal.SIGKILL)  # the main process only: its workers must follow it
                    break
            time.sleep(0.01)
        else:
            pytest.fail("the study did not get going")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    journal = live_journal()
    before = trials_of(journal, "killed")
    pids = {int(t.user_attrs["worker"].split(":")[1]) for t in before if "worker" in t.user_attrs}
    assert len(pids) == workers
    deadline = time.monotonic() + STUCK
    while time.monotonic() < deadline:  # worker processes die with the run (PR_SET_PDEATHSIG)
        if not any(_alive(pid) for pid in pids):
            break
        time.sleep(0.01)
    else:
        pytest.fail(f"worker processes {pids} outlived the killed run")
    before = trials_of(journal, "killed")
    finished = {t.number: (t.params, t.value) for t in before if t.state == TrialState.COMPLETE}
    running = [t.number for t in before if t.state == TrialState.RUNNING]
    assert running and KILL_AFTER <= len(finished) < trials
    assert not (out / "results.json").exists()  # a killed run writes no results

    # the resume in-process: the kill is what needs a process of its own (one interpreter start less)
    run(path, out, {"seed": 1, "resume": True, "workers": workers, "figures": False, "progress": False})
    assert active_staging(out) is None  # published
    after = trials_of(out / "search" / "optuna.journal", "killed")
    complete = [t for t in after if t.state == TrialState.COMPLETE]
    assert len(complete) == trials
    by_number = {t.number: t for t in after}
    for n, (params, value) in finished.items():  # nothing finished is lost or changed
        assert by_number[n].state == TrialState.COMPLETE
        assert by_number[n].params == params and by_number[n].value == value
    for n in running:  # the interrupted trials: FAIL, never counted, re-run with their parameters
        t = by_number[n]
        assert t.state == TrialState.FAIL and t.user_attrs.get("interrupted") is True
        if t.params:
            reruns = [r for r in complete if r.user_attrs.get("rerun_of") == n]
            assert len(reruns) == 1 and reruns[0].params == t.params
    assert not any(r.user_attrs.get("rerun_of") in finished for r in after)  # no finished trial repeated
    assert not [t for t in after if t.state == TrialState.RUNNING]
    res = json.loads((out / "results.json").read_text())["search"]
    assert res["trial_counts"]["complete"] == trials and res["resume"]["marked_failed"] == running


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (exited, not yet reaped by its parent) is not alive
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_two_workers_one_journal(tmp_path, monkeypatch):
    monkeypatch.setenv("OPTIM_SEARCH_TRIAL_DELAY", "0.02")
    path = write_study(tmp_path, name="two", trials=40, multistart=0, polish=0)
    out = run(path, tmp_path / "out", {"seed": 2, "workers": 2, "figures": False}).out
    ts = trials_of(out / "search" / "optuna.journal", "two")
    complete = [t for t in ts if t.state == TrialState.COMPLETE]
    assert len(complete) == 40
    assert len({t.user_attrs["worker"] for t in complete}) == 2
    assert not [t for t in ts if t.state in (TrialState.RUNNING, TrialState.FAIL)]


def test_workers_are_spawned_where_the_platform_cannot_fork(tmp_path, monkeypatch):
    """Without fork (macOS, Windows) the workers are spawned: each gets the Study by pickle and builds its problem
    itself, and together they end with exactly the trials asked on one journal."""
    import multiprocessing

    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    asked, get_context = [], multiprocessing.get_context
    monkeypatch.setattr(multiprocessing, "get_context", lambda method=None: asked.append(method) or get_context(method))
    path = write_study(tmp_path, name="spawned", trials=6, multistart=0, polish=0)
    out = run(path, tmp_path / "out", {"seed": 2, "workers": 2, "figures": False, "progress": False}).out
    ts = trials_of(out / "search" / "optuna.journal", "spawned")
    complete = [t for t in ts if t.state == TrialState.COMPLETE]
    assert len(complete) == 6 and not [t for t in ts if t.state in (TrialState.RUNNING, TrialState.FAIL)]
    pids = {int(t.user_attrs["worker"].split(":")[1]) for t in complete}
    assert pids and os.getpid() not in pids  # worker processes, not this one
    assert "spawn" in asked and "fork" not in asked


def test_fresh_start_without_resume_replaces_the_default_journal(tmp_path):
    path = write_study(tmp_path, name="again", trials=10, multistart=0, polish=0)
    out = run(path, tmp_path / "out", {"seed": 1, "figures": False}).out
    out = run(path, tmp_path / "out", {"seed": 1, "figures": False}).out
    ts = trials_of(out / "search" / "optuna.journal", "again")
    assert len(ts) == 10  # not 20: the old journal was deleted


def test_failed_designs_are_recorded_and_the_search_goes_on(tmp_path):
    # a soft rear axle makes the van oversteer: below about 70 kN/rad its critical speed
    # falls under 100 km/h and those designs have no steady state. The van's linear numbers, without its
    # tyre files: the closed form below is theirs, and no tyres stage runs (a quarter of the CPU otherwise)
    veh = light_commercial_vehicle()
    axles = "".join(f"    - {{name: {a.name}, x: {a.x!r}, cornering_stiffness: {a.cornering_stiffness!r}, load: {a.load!r}, "
                    f"steer: {a.steer!r}, tyres: {a.tyres}}}\n" for a in veh.axles)
    path = tmp_path / "soft_rear.yaml"
    path.write_text(
        "study: soft_rear\n"
        f"vehicle:\n  mass: {veh.mass!r}\n  yaw_inertia: {veh.yaw_inertia!r}\n  axles:\n{axles}"
        "maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}\n"
        "design:\n  variables:\n    - {name: cornering_stiffness, axle: rear, bounds: [20000.0, 300000.0]}\n"
        "search: {trials: 30, sampler: random, multistart: 0, polish: 1}\n")
    out = run(path, tmp_path / "out", {"seed": 5, "figures": False}).out
    res = json.loads((out / "results.json").read_text())["search"]
    failed = [t for t in res["trials"] if t["state"] == "FAIL"]
    assert res["trial_counts"]["complete"] == 30 and res["trial_counts"]["failed"] == len(failed) > 0
    front = veh.axles[0]
    x_rear = veh.axles[1].x
    for t in res["trials"]:  # closed form: the critical speed of a two-axle vehicle
        c_rear = t["params"]["cornering_stiffness[rear]"]
        C0, C1, C2 = front.cornering_stiffness + c_rear, front.cornering_stiffness * front.x + c_rear * x_rear, \
            front.cornering_stiffness * front.x**2 + c_rear * x_rear**2
        v_crit = np.sqrt((C0 * C2 - C1**2) / (veh.mass * C1)) if C1 > 0 else np.inf
        above = [v for v in (20, 60, 100) if v / 3.6 >= v_crit]
        if above:
            assert t["state"] == "FAIL"
            assert t["reason"].startswith(f"no steady state at {', '.join(map(str, above))} km/h")
        else:
            assert t["state"] == "COMPLETE"


def test_cmaes_and_grid_samplers_run(tmp_path):
    for sampler in ("cmaes", "grid"):
        path = write_study(tmp_path, name=f"s_{sampler}", trials=20, sampler=sampler, multistart=0, polish=0)
        out = run(path, tmp_path / sampler, {"seed": 1, "figures": False}).out
        res = json.loads((out / "results.json").read_text())["search"]
        assert res["trial_counts"]["complete"] == 20
        assert res["agreement"]["agree"] is True


def test_bad_search_block_is_a_one_line_error(tmp_path):
    path = write_study(tmp_path, name="bad_block")
    path.write_text(path.read_text().replace("sampler: tpe", "sampler: annealing"))
    with pytest.raises(StudyError) as exc:
        run(path, tmp_path / "out", {})
    assert any("search.sampler" in m for m in exc.value.messages)
    assert not (tmp_path / "out").exists()


# ---------------------------------------------------------------- PostgreSQL (postgres_url: tests/conftest.py)
def test_two_workers_on_postgresql(tmp_path, postgres_url):
    path = write_study(tmp_path, name="pg", trials=16, multistart=0, polish=0)
    out = run(path, tmp_path / "out", {"seed": 1, "workers": 2, "storage": postgres_url, "figures": False}).out
    ts = optuna.load_study(study_name="pg", storage=postgres_url).get_trials(deepcopy=False)
    complete = [t for t in ts if t.state == TrialState.COMPLETE]
    assert len(complete) == 16 and len({t.user_attrs["worker"] for t in complete}) == 2
    res = json.loads((out / "results.json").read_text())["search"]
    assert res["storage"] == postgres_url  # no password in this URL to hide
    with pytest.raises(StudyError, match="--resume"):  # never deletes a study on a server
        run(path, tmp_path / "out2", {"storage": postgres_url})
    run(path, tmp_path / "out3", {"storage": postgres_url, "resume": True, "figures": False})  # nothing left to do
    assert len(optuna.load_study(study_name="pg", storage=postgres_url).get_trials(states=(TrialState.COMPLETE,))) == 16
