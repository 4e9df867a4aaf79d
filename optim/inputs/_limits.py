"""Memory a study will need, estimated from its counts before any work starts, against what the machine has.

Each count in the schema has a hard maximum (``optim.schema.MAX``); this adds what the counts imply
together (designs x variables, grid points ^ variables, Sobol samples x parameters) and refuses a
study whose estimate exceeds half of the memory available now, naming the key that drives it.
The estimates are upper bounds of the arrays the stages hold at once (8-byte floats, a few copies),
not measurements.
"""
from __future__ import annotations

import os
from typing import TYPE_CHECKING

from optim.sweep._sampling import grid_levels

if TYPE_CHECKING:
    from optim.analyses.pareto._spec import ParetoSpec
    from optim.analyses.sensitivity._spec import SensitivitySpec
    from optim.schema import CoreSpec
    from optim.search._spec import SearchSpec
    from optim.sweep._spec import SweepSpec

SHARE = 0.5  # of the available memory a study may plan to use
GRID_POINTS_TOTAL = 1_000_000  # search grid: points ^ variables (they go into results.json, about 45 bytes each)
# bytes per search grid point the run keeps at its peak: the points, casadi's mapped outputs, the objective and
# feasibility as Python lists in the results, their JSON-clean copy, the JSON text of results.json and of the
# page's data (measured: tests/optim/inputs/test_limits.py checks this against the peak of a child process)
GRID_BYTES_PER_POINT = 600
WORKER_BYTES = 150_000_000  # a worker process: Python, casadi, numpy, optuna and the study's functions (measured: 110 MB)


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def available_bytes() -> int:
    """MemAvailable (Linux), else free physical pages; a large number when unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return 1 << 50


def _blocks(spec: CoreSpec) -> tuple[SweepSpec | None, SearchSpec | None, SensitivitySpec | None, ParetoSpec | None]:
    """The sweep, search, sensitivity and pareto blocks: the stage registry adds them to the study schema
    (``optim.stages.registry``), so the core's ``CoreSpec`` does not declare them; None when not given."""
    return (getattr(spec, "sweep", None), getattr(spec, "search", None), getattr(spec, "sensitivity", None),
            getattr(spec, "pareto", None))


def estimates(spec: CoreSpec, workers: int | None = None) -> list[tuple[tuple[str, ...], int]]:
    """(dotted location of the count that drives it, bytes) for each block that holds large arrays;
    ``workers``: the run's ``--workers`` (None: the default, one per core for sweeps, one for the search)."""
    out: list[tuple[tuple[str, ...], int]] = []
    sweep, search, sensitivity, pareto = _blocks(spec)
    n_axles = len(spec.vehicle.axles) if spec.vehicle.axles else 4  # presets have 2 or 4 axles
    n_speeds = len(spec.maneuver.speeds_kmh or range(4))  # a route: two equivalent stations and two extremes
    if spec.maneuver.kind == "route" and (spec.vehicle.kinematics == "exact" or spec.vehicle.model == "two_track"):
        from optim.routes._kind import MAX_STATIONS  # lazy: optim.routes._kind costs 2 ms at start-up

        n_speeds = MAX_STATIONS  # on the exact kinematics every distinct curved station, up to this many
    n_vars = len(spec.design.variables) if spec.design else 0
    if sweep is not None and n_vars:
        sw = sweep
        if sw.method == "grid":

            try:
                levels = grid_levels(n_vars, sw.points, sw.levels)
            except (ValueError, TypeError):
                levels = []
            n = 1
            for k in levels:
                n *= k
        else:
            n = sw.points or 0
        per_design = n_speeds * len(sw.radii or [None])
        cols = 12 + 3 * n_axles
        workers = cores() if workers is None else max(1, workers)
        if sw.store == "reduced":  # designs drawn block by block on each worker, no rows (optim.sweep._reduce)
            block = min(16384, max(n, 1)) * (n_vars + per_design * cols) * 8 * 3
            out.append((("sweep", "points"), workers * (block + (1 + n_axles) * 2047 * 256 * 8 + WORKER_BYTES)))
        else:
            chunk = min(sw.chunk_size, max(n, 1)) * per_design * cols * 8 * (2 * workers + 2)
            out.append((("sweep", "points"), 3 * n * n_vars * 8 + n * per_design * 4 * 8 + chunk + workers * WORKER_BYTES))
    if search is not None and n_vars in (1, 2) and search.grid_points:
        n = search.grid_points ** n_vars
        out.append((("search", "grid_points"), n * (GRID_BYTES_PER_POINT + 24 * n_vars)))
    if sensitivity is not None and sensitivity.sobol is not None:
        d = 4 * n_axles + 2 + n_vars + 3
        rows = sensitivity.sobol.samples * (d + 2)
        out.append((("sensitivity", "sobol", "samples"), rows * (d + n_axles + 2) * 8 * 3))
    for loc, trials in ((("search", "trials"), search.trials if search else 0),
                        (("pareto", "trials"), pareto.trials if pareto else 0)):
        if trials:
            search_workers = max(1, workers or 1) if loc[0] == "search" else 1  # spawned processes, each its own
            out.append((loc, trials * 4096 + (search_workers - 1) * WORKER_BYTES))  # optuna keeps every trial in memory
    return out


def check(spec: CoreSpec, workers: int | None = None) -> list[tuple[tuple[str, ...], str]]:
    """Semantic limits: [(dotted location, message)]."""
    errors: list[tuple[tuple[str, ...], str]] = []
    search = _blocks(spec)[1]
    if search is not None and spec.design is not None and search.grid_points:
        k = len(spec.design.variables)
        if k in (1, 2) and search.grid_points ** k > GRID_POINTS_TOTAL:
            errors.append((("search", "grid_points"), f"{search.grid_points}^{k} grid points exceed the limit of "
                                                      f"{GRID_POINTS_TOTAL} (they go into results.json)"))
    avail = available_bytes()
    for loc, need in estimates(spec, workers):
        if need > SHARE * avail:
            with_workers = f" with --workers {workers}" if workers is not None else ""
            errors.append((loc, f"would need about {need / 1e9:.3g} GB of memory{with_workers}, more than {SHARE:.0%} of "
                                f"the {avail / 1e9:.3g} GB available now: ask for less"))
    return errors
