"""The results folder: one run at a time, complete or clearly not, never outside its place.

Truth here is the file system itself (what exists, its sha256 recomputed by hashlib), never the
manifest's own say-so.
"""
import hashlib
import json
import os
import re
import resource
import subprocess
from pathlib import Path

import pytest
import yaml

from models.presets import light_commercial_vehicle
from optim import Caches, StudyError, run, rundir
from optim.cli import run_main
from optim.pipeline import load_study
from optim.runtime._progress import is_progress
from tests.optim.test_rundir_concurrency import Writer

ROOT = Path(__file__).resolve().parents[2]
VAN = ROOT / "studies" / "light_commercial_vehicle.yaml"  # the quickest shipped study
FAST = {"figures": False, "progress": False}
# one owner of the van study's graphs and solvers for the module's runs: what is tested is the folder,
# and a shared solver solves as a fresh one does (tests/optim/solvers/test_ipopt_reuse.py)
OWNER = Caches()


def sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


def snapshot(folder: Path) -> dict:
    """Every file and link under ``folder`` (not followed) -> sha256 or link target."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        for name in filenames + [d for d in dirnames if os.path.islink(os.path.join(dirpath, d))]:
            p = Path(dirpath) / name
            out[p.relative_to(folder).as_posix()] = os.readlink(p) if p.is_symlink() else sha(p)
    return out


@pytest.fixture(scope="module")
def van(tmp_path_factory) -> Path:
    """The van study (its name, maneuver and design) on the preset's linear numbers, without its tyre files and
    its compare block: what is tested is the folder a run writes, not the tyres stage or the other manoeuvres'
    answers, which cost most of a run's CPU (cvxpy, the Magic Formula solves, four more IPOPT problems)."""
    spec = yaml.safe_load(VAN.read_text())
    veh = light_commercial_vehicle()
    spec["vehicle"] = {"mass": veh.mass, "yaw_inertia": veh.yaw_inertia, "axles": [
        {"name": a.name, "x": a.x, "cornering_stiffness": a.cornering_stiffness, "load": a.load, "steer": a.steer,
         "tyres": a.tyres} for a in veh.axles]}
    del spec["compare"]
    path = tmp_path_factory.mktemp("study") / "light_commercial_vehicle.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def complete(tmp_path_factory, van):
    """A complete run of the van study (made once), and a copy factory."""
    out = tmp_path_factory.mktemp("van") / "out"
    run(van, out, FAST, caches=OWNER)
    return out


def copy_of(src: Path, dst: Path) -> Path:
    subprocess.run(["cp", "-a", str(src), str(dst)], check=True)
    return dst


def test_a_complete_run_is_its_manifest_and_every_hash(complete):
    m = json.loads((complete / "run.json").read_text())
    assert m["status"] == "complete" and m["study"] == "light_commercial_vehicle"
    assert set(m["artefacts"]) >= {"results.json", "report.md", "study_resolved.json"}
    for rel, info in m["artefacts"].items():
        assert sha(complete / rel) == info["sha256"], rel
    assert rundir.state(complete)[0] == "complete"
    assert not [p for p in complete.iterdir() if p.name.startswith((".staging-", ".")) and p.name != ".lock"]
    assert rundir.main([str(complete)]) == 0


def test_a_changed_artefact_makes_the_folder_not_complete(complete, tmp_path):
    out = copy_of(complete, tmp_path / "out")
    (out / "report.md").write_text("edited")
    verdict, reasons = rundir.state(out)
    assert verdict == "incomplete" and any("report.md: sha256 differs" in r for r in reasons)
    (out / "report.md").unlink()
    assert rundir.main([str(out)]) == 1


def test_second_run_into_a_locked_folder_exits_2_naming_folder_and_pid(complete, van, tmp_path, capsys):
    out = copy_of(complete, tmp_path / "out")
    before = snapshot(out)
    with pytest.raises(KeyboardInterrupt), rundir.RunDir(out, load_study(van), {}):  # holds the lock, on its own open file
        assert run_main([str(van), "--out", str(out), "--no-figures"]) == 2
        raise KeyboardInterrupt  # the first run ends without publishing
    err = capsys.readouterr().err
    assert f"--out {out}: another run (pid {os.getpid()}) is writing into this folder" in err
    after = snapshot(out)
    assert {k: v for k, v in after.items() if not k.startswith(".staging-")} == before  # the first run had not published


def test_failed_run_leaves_the_previous_complete_run_intact(complete, van, tmp_path, monkeypatch):
    out = copy_of(complete, tmp_path / "out")
    before = snapshot(out)
    import optim.pipeline as pipeline

    def broken(study, staging, options, caches=None):
        (staging / "report.md").write_text("half")
        raise RuntimeError("boom")

    monkeypatch.setattr(pipeline, "_write", broken)
    with pytest.raises(RuntimeError):
        run(van, out, FAST, caches=OWNER)
    staging = rundir.active_staging(out)
    assert json.loads((staging / "run.json").read_text())["status"] == "failed"
    assert {k: v for k, v in snapshot(out).items() if not k.startswith(".staging-")} == before
    assert rundir.state(out)[0] == "complete"

    monkeypatch.setattr(pipeline, "_write", lambda *a: (_ for _ in ()).throw(KeyboardInterrupt()))
    with pytest.raises(KeyboardInterrupt):
        run(van, out, FAST, caches=OWNER)
    assert json.loads((rundir.active_staging(out) / "run.json").read_text())["status"] == "interrupted"
    assert len([p for p in out.iterdir() if p.name.startswith(".staging-")]) == 1  # the failed one was cleaned

    monkeypatch.undo()
    (out / ".results.json.abc12345.tmp").write_text("a temp file of a killed run")
    (out / ".notes.v1.tmp").write_text("the user's: not a name the engine writes")
    run(van, out, FAST, caches=OWNER)  # a fresh run cleans what dead runs left, by name
    assert rundir.active_staging(out) is None and not (out / ".results.json.abc12345.tmp").exists()
    assert (out / ".notes.v1.tmp").read_text().startswith("the user's")
    assert rundir.state(out)[0] == "complete"


def test_another_studys_folder_is_refused_unless_forced(complete, van, tmp_path):
    out = copy_of(complete, tmp_path / "out")
    other = tmp_path / "other.yaml"
    other.write_text(van.read_text().replace("study: light_commercial_vehicle", "study: another"))
    before = snapshot(out)
    with pytest.raises(StudyError, match="holds a run of study 'light_commercial_vehicle', not 'another'.*--force"):
        run(other, out, FAST)
    assert snapshot(out) == before
    run(other, out, {**FAST, "force": True})
    assert json.loads((out / "results.json").read_text())["study"] == "another"
    assert rundir.state(out)[0] == "complete"


def test_resume_needs_the_same_fingerprint(complete, van, tmp_path):
    out = copy_of(complete, tmp_path / "out")
    with pytest.raises(StudyError, match="different study or --seed"):
        run(van, out, {**FAST, "resume": True, "seed": 7}, caches=OWNER)
    changed = tmp_path / "van.yaml"
    changed.write_text(van.read_text().replace("steer_deg: 1.0", "steer_deg: 1.2"))  # 1.5 deg would ask more than mu = 1.0 at 100 km/h
    with pytest.raises(StudyError, match="different study or --seed"):
        run(changed, out, {**FAST, "resume": True})
    run(van, out, {**FAST, "resume": True}, caches=OWNER)  # same inputs: continues from the published run
    m = json.loads((out / "run.json").read_text())
    first = json.loads((complete / "run.json").read_text())["run_id"]  # the copy's published run
    assert m["resumed_from"] == first and m["run_id"] != first
    assert rundir.state(out)[0] == "complete"


def test_symlinked_work_folders_refuse_the_run_and_their_targets_are_kept(complete, van, tmp_path):
    out = copy_of(complete, tmp_path / "out")
    outside = tmp_path / "outside"
    (outside / "chunks").mkdir(parents=True)
    (outside / "chunks" / "part-00000.parquet").write_text("not ours")
    (outside / "manifest.json").write_text("{}")
    (out / "sweep").symlink_to(outside, target_is_directory=True)
    (out / "search").symlink_to(tmp_path / "missing")  # dangling
    before = snapshot(outside)
    with pytest.raises(StudyError, match="search: a symbolic link inside the run folder"):
        run(van, out, FAST, caches=OWNER)
    assert snapshot(outside) == before
    assert (out / "sweep").is_symlink() and (out / "search").is_symlink()  # not the engine's to remove
    assert rundir.state(out)[0] == "complete"  # the published run is as it was


def test_remove_never_leaves_its_root(tmp_path):
    root = tmp_path / "root"
    (root / "a").mkdir(parents=True)
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "keep.txt").write_text("x")
    (root / "link").symlink_to(victim)
    for bad in (tmp_path / "victim", root, root / "..", root / "link" / "keep.txt", Path("/")):
        with pytest.raises(RuntimeError, match="refusing to delete"):
            rundir.remove(bad, root)
    rundir.remove(root / "link", root)  # the link goes, its target stays
    assert (victim / "keep.txt").exists() and not (root / "link").is_symlink()


def test_study_named_dotdot_is_refused_and_deletes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sweep" / "chunks").mkdir(parents=True)
    (tmp_path / "sweep" / "chunks" / "mine.txt").write_text("user data")
    bad = tmp_path / "dots.yaml"
    bad.write_text((ROOT / "studies" / "heavy_passenger_vehicle_sweep.yaml").read_text().replace(
        "study: heavy_passenger_vehicle_sweep", "study: .."))
    before = snapshot(tmp_path)
    assert run_main([str(bad)]) == 2
    err = capsys.readouterr().err
    assert "dots.yaml:1: study: '..' is not a safe name" in err
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("args, needle", [
    (["--seed", "-1"], "--seed -1: must be an integer from 0 to"),
    (["--seed", str(2**40)], "--seed 1099511627776"),
    (["--workers", "-5"], "--workers -5: must be an integer from 0"),
])
def test_cli_flags_are_checked_before_the_study_is_read(tmp_path, capsys, args, needle):
    assert run_main([str(tmp_path / "missing.yaml"), *args]) == 2  # the flag is reported, not the missing file
    err = capsys.readouterr().err
    assert needle in err and "no such study file" not in err


def test_out_problems_exit_2(tmp_path, capsys):
    a_file = tmp_path / "file"
    a_file.write_text("x")
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere")
    assert run_main([str(VAN), "--out", str(a_file), "--no-figures"]) == 2
    assert run_main([str(VAN), "--out", str(dangling), "--no-figures"]) == 2
    assert run_main([str(VAN), "--out", str(a_file / "sub"), "--no-figures"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0] == f"error: --out {a_file}: exists and is not a folder"
    assert err[1] == f"error: --out {dangling}: a dangling symlink (its target does not exist)"
    assert "is not a folder" in err[2]
    assert a_file.read_text() == "x" and not (tmp_path / "nowhere").exists()


def test_storage_journal_must_lie_inside_out(tmp_path):
    out = tmp_path / "out"
    for spec, needle in ((str(tmp_path / "x.journal"), "must lie inside the output folder"),
                         ("/etc/optuna.journal", "must lie inside the output folder"),
                         (str(out / "search" / "x.journal"), "not inside search/"),
                         (str(out / "x.db"), r"give a \*\.journal file path")):
        with pytest.raises(StudyError, match=needle):
            rundir.check_storage(spec, out)
    rundir.check_storage(str(out / "shared" / "x.journal"), out)
    rundir.check_storage("sqlite:////anywhere/x.db", out)  # a URL is the user's explicit choice


def test_non_finite_output_is_exit_1_naming_the_quantity(complete, van, tmp_path, monkeypatch, capsys):
    from optim.results import SolveResult

    real = SolveResult.to_dict

    def poisoned(self):  # the core's results as an overflow would leave them
        results = real(self)
        results["optimum"]["objective"] = float("nan")
        return results

    monkeypatch.setattr(SolveResult, "to_dict", poisoned)
    out = copy_of(complete, tmp_path / "out")
    before = snapshot(out)
    assert run_main([str(van), "--out", str(out), "--no-figures"]) == 1
    err = capsys.readouterr().err
    assert "error: a computed result is not a finite number: optimum.objective = nan" in err
    assert {k: v for k, v in snapshot(out).items() if not k.startswith(".staging-")} == before


def _limit_file_size(limit):
    def apply():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def forked_run(args, err: Path, limit: int) -> subprocess.CompletedProcess:
    """``python -m optim.run args`` with a file-size limit, in a process forked from the test with the engine
    imported (the limit and the process's exit are what is tested, not an interpreter's start-up)."""
    proc = Writer(args, err, setup=_limit_file_size(limit))
    rc = proc.wait(timeout=600)
    return subprocess.CompletedProcess(args, rc, "", proc.stderr())


def test_full_disk_is_one_line_and_keeps_the_previous_run(complete, van, tmp_path):
    """RLIMIT_FSIZE in the child: every write past 20 kB fails (EFBIG) as on a full disk."""
    out = copy_of(complete, tmp_path / "out")
    before = snapshot(out)
    proc = forked_run([van, "--out", out, "--no-figures"], tmp_path / "stderr.txt", 20_000)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert lines[0].startswith("error: no space left on device while writing ") and ".staging-" in lines[0]
    assert {k: v for k, v in snapshot(out).items() if not k.startswith(".staging-")} == before
    assert rundir.state(out)[0] == "complete"


def test_fingerprint_ignores_only_what_a_resume_may_change(tmp_path):
    base = (ROOT / "studies" / "heavy_passenger_vehicle_search.yaml").read_text()

    def fp(text, seed=None):
        p = tmp_path / "s.yaml"
        p.write_text(text)
        return rundir.fingerprint(load_study(p), {"seed": seed})

    ref = fp(base)
    assert fp(base.replace("trials: 200", "trials: 400").replace("multistart: 8", "multistart: 2")) == ref
    assert fp(base.replace("Is the steering", "Was the steering")) == ref  # the description
    assert fp(base.replace("sampler: tpe", "sampler: random")) != ref
    assert fp(re.sub(r"radius: [0-9.]+", "radius: 150.0", base, count=1)) != ref
    assert fp(base, seed=3) != ref


SEARCH = """\
study: full_journal
vehicle: {preset: heavy_passenger_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
search: {trials: 300, sampler: random, multistart: 0, polish: 0}
"""


def test_full_disk_while_the_search_writes_its_journal(tmp_path):
    """optuna's own journal write fails (EFBIG past 60 kB): one line naming the journal, not optuna's error."""
    path = tmp_path / "s.yaml"
    path.write_text(SEARCH)
    proc = forked_run([path, "--out", tmp_path / "out", "--no-figures", "--seed", 1], tmp_path / "stderr.txt", 60_000)
    assert proc.returncode == 1
    assert [line for line in proc.stderr.strip().splitlines() if not is_progress(line)] == [
        "error: no space left on device while writing the search's optuna journal (search/optuna.journal) "
        "(nothing published; the previous complete run is as it was)"]
    assert not (tmp_path / "out" / "results.json").exists()


def test_search_timeout_is_honoured_and_the_run_completes(tmp_path, monkeypatch):
    """A time budget ends the trials (whatever the count asked), and the run still completes and publishes."""
    monkeypatch.setenv("OPTIM_SEARCH_TRIAL_DELAY", "0.05")  # each trial takes at least 50 ms
    path = tmp_path / "s.yaml"
    path.write_text(SEARCH.replace("trials: 300", "trials: 100000, timeout: 1.0"))
    out = run(path, tmp_path / "out", {"seed": 1, "figures": False, "progress": False}).out
    search = json.loads((out / "results.json").read_text())["search"]
    assert 0 < search["trial_counts"]["complete"] <= 21  # at most 1 s / 50 ms + the one running at the deadline
    assert "the timeout of 1 s ended it" in (out / "report.md").read_text()
    assert rundir.state(out)[0] == "complete"
