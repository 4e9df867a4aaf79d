"""No escape through links: a link inside a run folder refuses the run, naming it, and nothing outside
the folder is written or deleted; ``python -m optim.rundir`` never calls a folder with a link complete.

Truth: the other folder's files (names and bytes) before and after, and the exit codes.
"""
import os
import shutil
import signal
from pathlib import Path

import pytest

from optim import run, rundir
from optim.cli import run_main
from optim.runtime import _nofollow as nofollow
from optim.runtime._output import atomic_write
from tests.optim.test_rundir_concurrency import popen, staged_chunks, study, wait_for

FAST = {"workers": 0, "figures": False, "progress": False}


def tree(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): (os.readlink(p) if p.is_symlink() else p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def elsewhere(tmp_path) -> Path:
    other = tmp_path / "elsewhere"
    other.mkdir()
    (other / ".notes.v1.tmp").write_text("the user's")
    (other / "part-00000.parquet").write_text("the user's too")
    return other


def test_a_symlinked_chunks_folder_in_a_killed_sweep_refuses_the_resume(tmp_path, capsys):
    out = tmp_path / "out"
    path = study(tmp_path, 21, points=240)
    proc = popen(path, out)
    try:
        assert wait_for(lambda: staged_chunks(out) >= 2, proc)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    staging = rundir.active_staging(out)
    other = elsewhere(tmp_path)
    before = tree(other)
    chunks = staging / "sweep" / "chunks"
    shutil.rmtree(chunks)
    chunks.symlink_to(other, target_is_directory=True)
    assert run_main([str(path), "--out", str(out), "--workers", "0", "--no-figures", "--resume"]) == 2
    err = capsys.readouterr().err
    assert f"error: {chunks}: a symbolic link inside the run folder" in err, err
    assert tree(other) == before  # nothing written there, nothing deleted
    assert chunks.is_symlink() and not (out / "results.json").exists()
    assert run_main([str(path), "--out", str(out), "--workers", "0", "--no-figures"]) == 2  # a fresh run is refused too
    assert tree(other) == before
    assert rundir.main([str(out)]) == 1


def test_rundir_reports_a_link_in_a_published_run_as_not_complete(tmp_path, capsys):
    out = tmp_path / "out"
    run(study(tmp_path, 22, points=40), out, FAST)
    assert rundir.main([str(out)]) == 0
    copy = tmp_path / "copy"
    shutil.copytree(out / "sweep" / "chunks", copy)
    shutil.rmtree(out / "sweep" / "chunks")
    (out / "sweep" / "chunks").symlink_to(copy, target_is_directory=True)  # the same bytes, through a link
    capsys.readouterr()
    assert rundir.main([str(out)]) == 1
    assert "sweep/chunks: a symbolic link" in capsys.readouterr().out


def test_a_link_at_a_name_the_run_writes_refuses_it(tmp_path):
    out = tmp_path / "out"
    van = Path(__file__).resolve().parents[2] / "studies" / "light_commercial_vehicle.yaml"
    run(van, out, FAST)
    other = elsewhere(tmp_path)
    before = tree(other)
    (out / "search").symlink_to(other, target_is_directory=True)
    with pytest.raises(nofollow.LinkError, match="search: a symbolic link inside the run folder"):
        run(van, out, FAST)
    assert tree(other) == before and (out / "search").is_symlink()


def test_atomic_write_in_a_guarded_folder_never_writes_through_a_link(tmp_path):
    root = tmp_path / "root"
    root.mkdir()
    other = elsewhere(tmp_path)
    (root / "sub").symlink_to(other, target_is_directory=True)
    (root / "file.json").symlink_to(other / ".notes.v1.tmp")
    with nofollow.guard(root):
        for target in (root / "sub" / "x.json", root / "file.json", root / "sub" / "deeper" / "y.json"):
            with pytest.raises(nofollow.LinkError):
                atomic_write(target, "{}")
    assert tree(other) == {".notes.v1.tmp": b"the user's", "part-00000.parquet": b"the user's too"}
