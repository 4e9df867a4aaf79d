"""How a run is carried out: its caches, fingerprint, run-folder writes, worker processes, progress, time limits."""

__all__: list[str] = []
