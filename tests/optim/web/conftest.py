"""The web tests' own fixtures: a headless browser, and optuna-dashboard over the main run's journal. The run
folders they read (``main_run``, ``sweep_run``, ``paper_run``) are the shared runs of tests/conftest.py."""
import os
import re
import shutil

import pytest


def _chromium():
    for name in (os.environ.get("CHROMIUM"), "chromium", "chromium-browser", "google-chrome"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


@pytest.fixture(scope="session")
def browser():
    """Headless Chromium driven by playwright, started once per process for the pages tested in it."""
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (pip install playwright)")
    exe = _chromium()
    if exe is None:
        pytest.skip("no chromium on PATH (Debian: apt-get install chromium)")
    pw = sync_api.sync_playwright().start()
    try:
        b = pw.chromium.launch(executable_path=exe, args=["--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu"])
    except Exception as exc:  # noqa: BLE001 - any launch failure is a reason to skip, said in one line
        pw.stop()
        pytest.skip(f"chromium ({exe}) does not start: {str(exc).splitlines()[0]}")
    yield b
    b.close()
    pw.stop()


@pytest.fixture(scope="session")
def tab(browser, tmp_path_factory):
    """One tab and one address for every report and index page the web tests open (test_browser.py's and
    test_hostile_report.py's, one xdist group): each page is copied to (or written at) the address before it is opened,
    so Chromium compiles plotly.js (4.6 MB, the same bytes at the same place in every page) once per test process
    instead of once per page, about 3 s of CPU each (V8 reuses the compiled script for the same source at the same
    address). A page is one self-contained file: its copy is the same page, and a file it fetched from beside it would
    be missing, an error the tests count. Yields the tab, the console errors and requests of the page being looked at
    (each test's opener resets them), and the address."""
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    seen: dict[str, list] = {"errors": [], "requests": []}
    page.on("console", lambda m: seen["errors"].append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: seen["errors"].append(str(e)))
    page.on("request", lambda r: seen["requests"].append(r.url))  # also the requests aborted below
    page.route(re.compile(r"^(?!file:).*"), lambda route: route.abort())  # offline: nothing but files
    yield page, seen, tmp_path_factory.mktemp("page") / "page.html"
    page.close()


@pytest.fixture(scope="module")
def dashboard(main_run):
    """optuna-dashboard's own WSGI app over the main run's search journal, served on loopback: its URL."""
    import threading
    from wsgiref.simple_server import WSGIRequestHandler, make_server

    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    optuna_dashboard = pytest.importorskip("optuna_dashboard", reason="optuna-dashboard is not installed")

    class Quiet(WSGIRequestHandler):
        def log_message(self, *args):
            pass

    storage = JournalStorage(JournalFileBackend(str(main_run / "search" / "optuna.journal")))
    server = make_server("127.0.0.1", 0, optuna_dashboard.wsgi(storage), handler_class=Quiet)  # bound: ready
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_port}"
    server.shutdown()
    thread.join()
    server.server_close()
