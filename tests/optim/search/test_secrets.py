"""No secret on disk or screen: a storage URL's password never reaches a file of the run folder or the
terminal, after a fresh run, a resume, or a refused run.

Truth: the bytes of every file under the run folder (walked without the engine's help) and everything
the command line printed, searched for the password.
"""
import os
from pathlib import Path

import pytest

from optim import rundir
from optim.cli import run_main
from tests.optim.search.test_search import write_study

ROOT = Path(__file__).resolve().parents[3]
PASSWORD = "Hunter2Secret-f00d"


@pytest.fixture
def url_with_password(postgres_url):
    """The test server's URL (tests/conftest.py) with a password: the server trusts local connections, so any
    password is accepted, and a fake one does."""
    return postgres_url.replace("://postgres@", f"://postgres:{PASSWORD}@")


def files_holding(folder: Path, secret: str) -> list[str]:
    hits = []
    for dirpath, _dirs, names in os.walk(folder):
        for name in names:
            p = Path(dirpath) / name
            if not p.is_symlink() and secret.encode() in p.read_bytes():
                hits.append(str(p.relative_to(folder)))
    return hits


def test_masked_hides_every_urls_password():
    assert rundir.masked("postgresql+psycopg2://u:pw@h:5/db and mysql://a:b%40c@x/y") == \
        "postgresql+psycopg2://u:***@h:5/db and mysql://a:***@x/y"
    assert rundir.masked("failed for b@c", "mysql://a:b%40c@x/y") == "failed for ***"  # the unquoted spelling too
    assert rundir.masked("sqlite:///file.db") == "sqlite:///file.db"


def test_the_storage_password_is_on_no_file_and_no_screen(tmp_path, url_with_password, capfd):
    assert PASSWORD in url_with_password
    path = write_study(tmp_path, name="secret_pg", trials=6, multistart=0, polish=0)
    out = tmp_path / "out"
    assert run_main([str(path), "--out", str(out), "--storage", url_with_password, "--no-figures", "--seed", "1"]) == 0
    assert run_main([str(path), "--out", str(out), "--storage", url_with_password, "--no-figures", "--seed", "1",
                 "--resume"]) == 0
    # refused: the study is already on the server; the message names the storage
    assert run_main([str(path), "--out", str(tmp_path / "out2"), "--storage", url_with_password, "--no-figures"]) == 2
    printed = capfd.readouterr()
    assert PASSWORD not in printed.out + printed.err
    assert "postgres:***@" in printed.err
    assert files_holding(tmp_path, PASSWORD) == []
    manifest = (out / "run.json").read_text()
    assert "postgres:***@" in manifest  # the URL is kept, its password masked
