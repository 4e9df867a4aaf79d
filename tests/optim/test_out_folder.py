"""The output folder is the engine's: a folder of the user's is refused, and inside its own folder the
engine removes only what it made, by name.

Truth: the file system before and after (every file's bytes), and the exit code of the command line.
"""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from optim import Caches, run, rundir
from optim.cli import run_main

ROOT = Path(__file__).resolve().parents[2]
VAN = ROOT / "studies" / "light_commercial_vehicle.yaml"
FAST = {"figures": False, "progress": False}
# one owner of the van study's graphs and solvers for the module's runs: what is tested is the folder,
# and a shared solver solves as a fresh one does (tests/optim/solvers/test_ipopt_reuse.py)
OWNER = Caches()


def tree(folder: Path) -> dict:
    out = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        for name in filenames + dirnames:
            p = Path(dirpath) / name
            out[p.relative_to(folder).as_posix()] = os.readlink(p) if p.is_symlink() else (
                None if p.is_dir() else p.read_bytes())
    return out


def test_the_users_folder_is_refused_with_exit_2_and_its_files_kept(tmp_path):
    # the shell reproduction, as a user types it
    script = ("mkdir -p P/search P/sweep; echo work > P/search/thesis.tex; echo a,b > P/sweep/data.csv; "
              f"{sys.executable} -m optim.run {VAN} --out P --no-figures")
    done = subprocess.run(["sh", "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("error: --out P: exists, is not empty and holds no run manifest"), done.stderr
    assert "P/s" in done.stderr and "Traceback" not in done.stderr
    assert (tmp_path / "P/search/thesis.tex").read_text() == "work\n"
    assert (tmp_path / "P/sweep/data.csv").read_text() == "a,b\n"
    assert sorted(tree(tmp_path / "P")) == ["search", "search/thesis.tex", "sweep", "sweep/data.csv"]


@pytest.mark.parametrize("force", [False, True])
def test_force_does_not_open_a_foreign_folder(tmp_path, capsys, force):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    before = tree(out)
    assert run_main([str(VAN), "--out", str(out), "--no-figures", *(["--force"] if force else [])]) == 2
    assert f"--out {out}: exists, is not empty" in capsys.readouterr().err
    assert tree(out) == before  # not even a lock file


def test_root_home_and_working_folder_are_refused(tmp_path, monkeypatch, capsys):
    home = tmp_path / "home"
    home.mkdir()
    monkeypatch.setenv("HOME", str(home))
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    for out, what in (("/", "the filesystem root"), (str(home), "the home folder"), (".", "the working folder"),
                      (str(work), "the working folder")):
        assert run_main([str(VAN), "--out", out, "--no-figures"]) == 2
        assert f"--out {out}: is {what}" in capsys.readouterr().err
    assert tree(home) == {} and tree(work) == {}


def test_an_empty_folder_and_the_engines_own_folder_are_accepted(tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    run(VAN, out, FAST, caches=OWNER)
    assert rundir.state(out)[0] == "complete"
    (out / "notes.txt").write_text("the user's, beside a run")
    run(VAN, out, FAST, caches=OWNER)  # a run manifest of this engine: its folder
    assert (out / "notes.txt").read_text() == "the user's, beside a run"  # not listed: not removed


def test_a_committed_report_without_manifest_is_the_engines_folder(tmp_path):
    out = tmp_path / "shipped"
    out.mkdir()
    (out / "report.md").write_text("# Study `light_commercial_vehicle`\n\nas committed\n")
    (out / "wear_vs_speed.png").write_bytes(b"\x89PNG old")
    run(VAN, out, FAST, caches=OWNER)
    assert rundir.state(out)[0] == "complete" and "as committed" not in (out / "report.md").read_text()


@pytest.fixture(scope="module")
def complete(tmp_path_factory):
    """A complete run of the van study, made once: the tests below start from a copy of it."""
    out = tmp_path_factory.mktemp("van") / "out"
    run(VAN, out, FAST, caches=OWNER)
    return out


def test_a_user_folder_at_a_name_the_run_publishes_is_refused(tmp_path, complete):
    out = shutil.copytree(complete, tmp_path / "out", symlinks=True)
    (out / "study_resolved.json").unlink()
    m = json.loads((out / "run.json").read_text())
    m["artefacts"] = {k: v for k, v in m["artefacts"].items() if k != "study_resolved.json"}
    (out / "run.json").write_text(json.dumps(m))
    (out / "study_resolved.json").mkdir()
    (out / "study_resolved.json" / "thesis.tex").write_text("work")
    with pytest.raises(rundir.StudyError, match="study_resolved.json is a folder this engine did not write"):
        run(VAN, out, FAST, caches=OWNER)
    assert (out / "study_resolved.json" / "thesis.tex").read_text() == "work"


def test_cleaning_removes_only_the_engines_staging_by_name(tmp_path, complete):
    out = shutil.copytree(complete, tmp_path / "out", symlinks=True)
    user = out / ".staging-mine"
    user.mkdir()
    (user / "keep.txt").write_text("not a run")
    fake = out / ".staging-20260101T000000Z-0123abcd"  # the engine's name pattern, but no manifest naming it
    fake.mkdir()
    (fake / "keep.txt").write_text("not a run either")
    unborn = out / ".staging-20260101T000000Z-89abcdef"  # killed between mkdir and its manifest
    unborn.mkdir()
    (unborn / ".run.json.k2j4h5g6.tmp").write_text("{")
    run(VAN, out, FAST, caches=OWNER)
    assert (user / "keep.txt").exists() and (fake / "keep.txt").exists() and not unborn.exists()
