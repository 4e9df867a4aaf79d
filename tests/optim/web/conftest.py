"""The web tests' own fixture: optuna-dashboard over the main run's journal. The run folders they read
(``main_run``, ``sweep_run``, ``paper_run``) are the shared runs of tests/conftest.py."""
import pytest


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
