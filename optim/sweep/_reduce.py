"""Reduced sweeps (``sweep: {store: reduced}``): only what the report needs, reduced on each worker
as its chunk is computed; no row goes to disk.

Each worker draws its chunk's designs itself, block by block (``DesignSource.chunk``: the grid by
index, the scrambled Sobol sequence from an engine the worker keeps, so no design array of the whole
sweep exists anywhere and no worker steps through the sequence more than once), evaluates and
reduces them to a ``Reduction``: on the compiled route in one C loop per block
(``optim.sweep._fused``: no output array is written), else with casadi's map and ``reduce_outputs``
(numpy; the reference the C loop is tested against):

- counts: designs, feasible, without a steady state at some speed, breaking a constraint;
- the best ``k`` feasible designs (objective, then design index, ascending);
- per pair of variables, the minimum objective of the feasible designs in each heat-map bin
  (the bins of ``optim.sweep._plots.edges`` over the sample's levels, or even bins);
- log histograms of the objective (per feasible design) and of each axle's wear (per feasible
  design x value x speed): bins of relative width 2^-``MANTISSA_BITS`` taken from the float's
  bits (exponent and leading mantissa bits), so quantiles read from them are within
  ``QUANTILE_RTOL`` relative of the exact ones, and reductions of chunks merge exactly.

The main process merges reductions as they arrive and checkpoints the merged state with the list
of chunks in it (``sweep/reduced.npz``, written atomically at most every ``CHECKPOINT`` s and at
the end): ``--resume`` continues from it. Memory is bounded by the block size and the histogram
range, not by the number of designs.
"""
from __future__ import annotations

import io
import itertools
import json
import os
import time
import warnings
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from optim.runtime._deadline import Deadline, Stopped
from optim.runtime._fingerprint import digest, fingerprint
from optim.runtime._output import atomic_write
from optim.runtime._procs import die_with_parent
from optim.runtime._progress import bar as progress_bar
from optim.sweep import _worker as worker
from optim.sweep._fused import FusedReducer
from optim.sweep._model import SweepModel
from optim.sweep._plots import BINS, edges
from optim.sweep._reduction import (  # noqa: F401 - QUANTILES, log_keys, key_bounds: named here too
    COUNTS,
    MANTISSA_BITS,
    QUANTILE_RTOL,
    QUANTILES,
    SHIFT,
    LogHistogram,
    Reduction,
    key_bounds,
    log_keys,
)
from optim.sweep._sampling import grid_levels
from optim.sweep._saturating import FastPass, fast_pass, reduce_block
from optim.sweep._vector import vector_path

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence
    from concurrent.futures import Future

    from scipy.stats import qmc

    from optim.study import Study
    from optim.sweep._spec import SweepSpec

CHECKPOINT = 2.0  # s between checkpoints of the merged state
BLOCK = 16384  # designs evaluated and reduced at once inside a task (their outputs fit in the cache)
STATE = "reduced.npz"


# ---------------------------------------------------------------- designs, chunk by chunk
@dataclass
class DesignSource:
    """The sweep's designs by global index, drawn chunk by chunk (equal to ``sampling.samples``)."""

    method: str  # grid | sobol
    lower: np.ndarray
    upper: np.ndarray
    levels: list[int] = field(default_factory=list)  # grid: levels per variable
    seed: int = 0
    n: int = 0

    @classmethod
    def from_spec(cls, study: Study, spec: SweepSpec) -> DesignSource:
        bounds = np.asarray([v.bounds for v in study.variables], float)
        method = spec.method
        if method == "grid":
            levels = grid_levels(len(bounds), spec.points, spec.levels)
            return cls("grid", bounds[:, 0], bounds[:, 1], levels, 0, int(np.prod(levels, dtype=np.int64)))
        if method == "sobol":
            if spec.points is None:  # the sweep block's validator requires points for sobol
                raise ValueError("method sobol needs points")
            return cls("sobol", bounds[:, 0], bounds[:, 1], [], spec.seed, spec.points)
        raise ValueError(f"store: reduced draws designs chunk by chunk: method grid or sobol, not {method}")

    def axes(self) -> list[np.ndarray]:
        return [np.linspace(a, b, k) for a, b, k in zip(self.lower, self.upper, self.levels)]

    def chunk(self, a: int, b: int) -> np.ndarray:
        """Designs [a, b) as a (b - a) x n_variables array."""
        if self.method == "grid":
            idx = np.unravel_index(np.arange(a, b, dtype=np.int64), self.levels)  # C order: as meshgrid(ij).ravel()
            return np.column_stack([ax[i] for ax, i in zip(self.axes(), idx)])
        engine = _sobol(len(self.lower), self.seed, a)
        with warnings.catch_warnings():  # n not a power of 2: balance is slightly off, still valid
            warnings.simplefilter("ignore", UserWarning)
            unit = engine.random(b - a)
        unit *= self.upper - self.lower  # qmc.scale's arithmetic, in place and without its range checks
        unit += self.lower
        return unit

    def heat_edges(self) -> list[np.ndarray]:
        """Heat-map bin edges per variable: one bin per level of a grid, else ``BINS`` even bins."""
        if self.method == "grid":
            return [edges(ax, a, b) for ax, a, b in zip(self.axes(), self.lower, self.upper)]
        if self.n <= BINS:
            D = self.chunk(0, self.n)
            return [edges(D[:, j], a, b) for j, (a, b) in enumerate(zip(self.lower, self.upper))]
        return [np.linspace(a, b, BINS + 1) for a, b in zip(self.lower, self.upper)]


def _sobol(d: int, seed: int, a: int) -> qmc.Sobol:
    """The scrambled Sobol engine of (d, seed) standing at point ``a``.

    ``qmc.Sobol.fast_forward`` steps through every skipped point, so a worker keeps its engine and
    only skips the chunks the other workers took (chunks are handed out in ascending order): over a
    whole sweep each worker steps through the sequence once instead of once per chunk."""
    from scipy.stats import qmc  # start-up time: scipy.stats loads only when used (python -X importtime)

    engines = worker.state().engines  # (dimension, seed) -> the engine where this process's last chunk ended
    engine = engines.get((d, seed), lambda: qmc.Sobol(d, scramble=True, rng=seed))
    if engine.num_generated > a:
        engine = engines.items[(d, seed)] = qmc.Sobol(d, scramble=True, rng=seed)
    if a > engine.num_generated:
        engine.fast_forward(a - engine.num_generated)
    return engine


def empty(model: SweepModel, source: DesignSource, k: int) -> Reduction:
    nvar = len(model.variables)
    pairs = list(itertools.combinations(range(nvar), 2))
    e = source.heat_edges()
    return Reduction(k, pairs, best_design=np.zeros((0, nvar)),
                     heat=[np.full((len(e[j]) - 1, len(e[i]) - 1), np.inf) for i, j in pairs],
                     wear_hist=[LogHistogram() for _ in model.axles])


def reduce_outputs(model: SweepModel, Y: np.ndarray, D: np.ndarray, start: int, k: int,
                   heat_edges: Sequence[np.ndarray]) -> Reduction:
    """The reduction of designs D (global indices from ``start``) from their outputs Y (n x n_values x ny)."""
    n, nv = len(D), len(model.values)
    ns = len(model.speeds)
    sm = model.layout["stability_margin"][0]
    margin = Y[:, :, sm:sm + ns]
    steady_v = margin.min(axis=2) > 0  # n x nv (NaN: not steady)
    s, ng, _ = model.layout["constraints"]
    g = Y[:, :, s:s + ng]
    cons_v = np.all((g >= model.lower) & (g <= model.upper), axis=2)
    steady = steady_v.all(axis=1)
    feasible = (steady_v & cons_v).all(axis=1)
    obj = Y[:, :, model.layout["objective"][0]].mean(axis=1) if nv > 1 else Y[:, 0, model.layout["objective"][0]]
    good = feasible & np.isfinite(obj)
    counts = {"designs": n, "feasible": int(np.count_nonzero(feasible)), "no_steady_state": int(n - np.count_nonzero(steady)),
              "constraint_broken": int(np.count_nonzero(steady & ~feasible)),
              "objective_not_finite": int(np.count_nonzero(feasible & ~np.isfinite(obj)))}
    gi = np.flatnonzero(good)
    fg = obj[gi]
    if gi.size > k:
        part = np.argpartition(fg, k - 1)[:k]
        cut = fg[part].max()  # keep ties at the cut, so the index order of equal objectives survives
        part = np.flatnonzero(fg <= cut)
        gi, fg = gi[part], fg[part]
    order = np.lexsort((gi, fg))[:k]
    bi = gi[order]
    ug = Y[bi, 0, model.layout["understeer_gradient"][0]]
    red = Reduction(k, list(itertools.combinations(range(D.shape[1]), 2)), counts, bi.astype(np.int64) + start,
                    obj[bi], D[bi], ug)
    Dg, og = D[good], obj[good]
    bins = [np.clip(np.searchsorted(e, Dg[:, j], side="right") - 1, 0, len(e) - 2) for j, e in enumerate(heat_edges)]
    for i, j in red.pairs:
        nx, ny = len(heat_edges[i]) - 1, len(heat_edges[j]) - 1
        grid = np.full(nx * ny, np.inf)
        np.minimum.at(grid, bins[j] * nx + bins[i], og)
        red.heat.append(grid.reshape(ny, nx))
    red.objective_hist = LogHistogram.of(og)
    w0 = model.layout["wear"][0]
    na = len(model.axles)
    Wg = Y[:, :, w0:w0 + na * ns][good]  # only the wear block of the feasible designs
    # wear element (axle a, speed k) sits at w0 + a + n_axles * k (column-major)
    red.wear_hist = [LogHistogram.of(Wg[:, :, a::na]) for a in range(na)]
    return red


def fused_reducer(model: SweepModel, k: int, heat_edges: Sequence[np.ndarray]) -> FusedReducer | None:
    """``optim.sweep._fused.FusedReducer`` of the model (the compiled C route), or None (backend casadi)."""
    if model.resolved_backend() != "c":
        return None
    key = (model.function, tuple(model.values), k, b"".join(np.asarray(e, float).tobytes() for e in heat_edges))
    return worker.state().fused.get(key, lambda: FusedReducer(model, heat_edges, k))  # compiled or loaded once per process


# design-values (designs x values) from which a sweep on linear tyres (the closed form) takes the vector pass: its
# kernel is compiled once per model into the per-user cache (2.7 s of gcc for the main sweep's model on the small-angle
# kinematics), and then evaluates the sweep 2-3 times as fast as the fused scalar loop (2026-12-21: 3.2-3.4e7 against
# 1.2-1.5e7 design-speed points/s on two workers, 1e8 points), about 4.5e-7 CPU seconds less per design-value:
# repaid from about 6e6 design-values on a cold cache. Below it, the fused scalar loop, the bits of casadi's C.
VECTOR_MIN = 5_000_000


def vector_pass(model: SweepModel, fused: FusedReducer | None) -> FastPass | None:
    """A sweep on linear tyres on the vector path (``optim.sweep._vector``, eight designs per instruction, four on
    AVX2): a ``FastPass`` of the fused reducer's own function that misses no design, its outputs reduced by the
    fused loop; its values are the fused loop's within the vector path's last bits (1e-12 relative: libmvec, FMA,
    products by reciprocals), counts, feasibility and rankings the same but for ties within them. None on the
    scalar route or without the vector path (saturating tyres have their fast schedule, ``fast_pass``).
    ``run_reduced`` takes it for sweeps of at least ``VECTOR_MIN`` design-values."""
    if fused is None or model.fast_function or not vector_path():
        return None
    def make() -> FastPass:
        f = fused.function
        d, value = ca.SX.sym("d", f.nnz_in(0)), ca.SX.sym("value")
        everywhere = ca.Function("sweep_vector", [d, value], [f(d, value), ca.SX(1)], ["d", "value"], ["y", "ok"])
        return FastPass(model, vector=True, function=everywhere)

    key = ("vector", model.function, tuple(model.values))
    return worker.state().passes.get(key, make)  # built, compiled (or loaded) once per process


def _worker_init() -> None:
    """Initialiser of a reducing pool worker: it dies with its parent and holds its one state (``optim.sweep._worker``)."""
    die_with_parent()
    worker.state()


def reduce_chunk(model: SweepModel, source: DesignSource, a: int, b: int, k: int,
                 heat_edges: Sequence[np.ndarray], vector: bool = False) -> Reduction:
    """The task a worker runs: draw designs [a, b), evaluate them, reduce.

    Compiled route: block by block, drawn and then evaluated and reduced in one C loop
    (``optim.sweep._fused``). Else (backend casadi) casadi's map and ``reduce_outputs``."""

    key = (model.function, model.backend, tuple(model.values), model.fast_function)
    model = worker.state().models.get(key, lambda: model)  # its evaluator built once per process
    fused = fused_reducer(model, k, heat_edges)
    fast = fast_pass(model) if fused is not None else None
    if fast is None and vector:  # linear tyres, a large sweep: the run decided (run_reduced), the same for every chunk
        fast = vector_pass(model, fused)
    if fused is not None and fast is not None:  # the vectorised pass, its misses (saturating tyres) re-solved robustly
        resolved, trying = 0, True
        for s in range(a, b, BLOCK):
            Ds = source.chunk(s, min(b, s + BLOCK))
            if trying:
                missed = reduce_block(fused, fast, Ds, s)
                trying = 2 * missed <= len(Ds)  # most missed (near the friction limit): the robust graph alone
            else:
                fused.add(Ds, s)
                missed = len(Ds)
            resolved += missed
        red = fused.take()
        red.resolved = resolved
        return red
    if fused is not None:
        for s in range(a, b, BLOCK):
            fused.add(source.chunk(s, min(b, s + BLOCK)), s)
        return fused.take()
    merged: Reduction | None = None
    for s in range(a, b, BLOCK):  # blocks whose outputs stay in the cache while they are reduced
        Ds = source.chunk(s, min(b, s + BLOCK))
        Y = np.stack([model.evaluate(Ds, v) for v in model.values], axis=1)
        part = reduce_outputs(model, Y, Ds, s, k, heat_edges)
        merged = part if merged is None else merged.merge(part)
    if merged is None:
        raise ValueError(f"designs [{a}, {b}): a chunk holds at least one design")
    return merged


# ---------------------------------------------------------------- checkpoint
def _save(path: Path, red: Reduction, done: set[int], fingerprint: str) -> None:

    arrays: dict[str, np.ndarray] = {"best_index": red.best_index, "best_objective": red.best_objective, "best_design": red.best_design,
              "best_understeer": red.best_understeer, "done": np.array(sorted(done), np.int64)}
    for p, grid in enumerate(red.heat):
        arrays[f"heat_{p}"] = grid
    hists = [red.objective_hist, *red.wear_hist]
    for h_i, h in enumerate(hists):
        arrays[f"hist_{h_i}"] = h.counts
    meta = {"fingerprint": fingerprint, "counts": red.counts, "k": red.k, "resolved": red.resolved,
            "hists": [[h.start, h.nonpositive, h.nonfinite] for h in hists]}
    arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)
    buf = io.BytesIO()
    # numpy's stub checks the named arrays against its allow_pickle flag too (a bool): the names are never that
    np.savez(buf, **arrays)  # type: ignore[arg-type]
    atomic_write(path, buf.getvalue())


def _load(path: Path, base: Reduction, fingerprint: str) -> tuple[Reduction, set[int]] | None:
    """(merged reduction, done chunks) from a checkpoint of the same sweep, else None."""
    try:
        with np.load(path) as z:
            meta = json.loads(bytes(z["meta"]).decode())
            if meta["fingerprint"] != fingerprint or meta["k"] != base.k:
                raise ValueError(f"{path}: the reduced state there comes from a different sweep; run without --resume")
            hists = [LogHistogram(s, z[f"hist_{i}"].astype(np.int64), npos, nfin)
                     for i, (s, npos, nfin) in enumerate(meta["hists"])]
            red = Reduction(base.k, base.pairs, meta["counts"], z["best_index"], z["best_objective"], z["best_design"],
                            z["best_understeer"], [z[f"heat_{p}"] for p in range(len(base.pairs))], hists[0], hists[1:],
                            int(meta.get("resolved", 0)))
            return red, set(z["done"].tolist())
    except (OSError, KeyError, EOFError):
        return None


# ---------------------------------------------------------------- running it
def run_reduced(study: Study, spec: SweepSpec, folder: Path | str, resume: bool = False, workers: int | None = None,
                progress: bool = True, clock: Callable[[], float] | None = None,
                ) -> tuple[dict[str, Any], Reduction, SweepModel, DesignSource]:
    """Compute (or finish) the reduced sweep of ``study``; returns (summary dict, Reduction, model, source).

    ``spec.timeout_s``: no chunk starts after that long (on ``clock``, default ``optim.runtime._deadline.now``), but
    one is always computed; the state saved holds the chunks done and the summary's ``stopped`` says
    how many points they hold (``--resume`` computes the rest)."""

    out = Path(folder)
    source = DesignSource.from_spec(study, spec)
    model = SweepModel.from_study(study, spec.radii or None, spec.backend, fast=True)  # as runner.sweep_model, and the fast pass
    k = spec.best
    chunk = spec.chunk_size
    n_chunks = -(-source.n // chunk)
    fp = digest({"run": fingerprint(study), "bits": MANTISSA_BITS})  # the sweep block is in it; k (best): checked apart
    heat_edges = source.heat_edges()
    state, done = empty(model, source, k), set[int]()
    path = out / STATE
    if resume and path.exists():
        loaded = _load(path, state, fp)
        if loaded is not None:
            state, done = loaded
    elif path.exists():
        path.unlink()
    out.mkdir(parents=True, exist_ok=True)
    todo = [c for c in range(n_chunks) if c not in done]
    resumed = n_chunks - len(todo)
    vector, width = False, 0  # the vector pass taken (linear tyres); designs per instruction of the first pass (0: scalar)
    if todo:
        fused = fused_reducer(model, k, heat_edges)
        fast = fast_pass(model)  # each compiled (or loaded) once here, so the workers find the libraries cached
        if fast is None and source.n * len(model.values) >= VECTOR_MIN:
            fast = vector_pass(model, fused)
            vector = fast is not None
        width = fast.batch.width if fast is not None and fast.batch.vector else 0
        if source.method == "sobol":
            from scipy.stats import qmc  # noqa: F401  (imported once here: forked workers inherit it)
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    per_design = len(model.values) * len(model.speeds)
    bounds = [(c * chunk, min(source.n, (c + 1) * chunk)) for c in range(n_chunks)]
    bar = progress_bar(total=source.n * per_design, initial=sum(b - a for c, (a, b) in enumerate(bounds) if c in done) * per_design,
               unit="point", unit_scale=True, desc="sweep (reduced)", disable=not progress, mininterval=0.5)
    start = last = time.perf_counter()
    deadline = Deadline(spec.timeout_s, clock)
    made: list[int] = []  # chunks computed by this run

    def absorb(c: int, red: Reduction) -> None:
        nonlocal state, last
        state = state.merge(red)
        done.add(c)
        made.append(c)
        a, b = bounds[c]
        bar.update((b - a) * per_design)
        now = time.perf_counter()
        if now - last >= CHECKPOINT:
            _save(path, state, done, fp)
            last = now

    try:
        if workers <= 1 or len(todo) <= 1:
            executor = "in-process"
            for c in todo:
                if made and deadline.passed():
                    break
                absorb(c, reduce_chunk(model, source, *bounds[c], k, heat_edges, vector))
        else:
            executor = f"process pool ({workers} workers)"
            queue = list(todo)
            pending: dict[Future[Reduction], int] = {}
            with ProcessPoolExecutor(workers, initializer=_worker_init) as pool:
                while queue or pending:
                    if queue and len(queue) < len(todo) and deadline.passed():  # past the limit: finish those in flight
                        queue = []
                    while queue and len(pending) < 2 * workers:  # bounded: a few chunks in flight
                        c = queue.pop(0)
                        pending[pool.submit(reduce_chunk, model, source, *bounds[c], k, heat_edges, vector)] = c
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        absorb(pending.pop(fut), fut.result())
    finally:
        bar.close()
        if todo:
            _save(path, state, done, fp)
    wall = time.perf_counter() - start
    computed = sum(bounds[c][1] - bounds[c][0] for c in made) * per_design
    left = sum(bounds[c][1] - bounds[c][0] for c in range(n_chunks) if c not in done) * per_design
    summary = {
        "store": "reduced",
        "method": source.method,
        "n_designs": source.n,
        "n_points": source.n * per_design,
        "points_per_design": per_design,
        "values": model.values,
        "value_column": model.value_column,
        "speeds": model.speeds,
        "chunk_size": chunk,
        "n_chunks": n_chunks,
        "chunks_resumed": resumed,
        "chunks_computed": len(made),
        "backend": model.resolved_backend(),
        "executor": executor,
        "wall_time": wall,
        "points_per_second": computed / wall if wall > 0 and computed else None,
        "vector_width": width,
        "resolved_designs": state.resolved,  # saturating tyres: designs solved by the robust graph, not the fast pass
        "state_file": f"sweep/{STATE}",
        **({"stopped": Stopped(spec.timeout_s, source.n * per_design - left, source.n * per_design, "points")} if left else {}),
    }
    return summary, state, model, source


def summarise(red: Reduction, model: SweepModel, source: DesignSource) -> dict[str, Any]:
    """The reduction as results.json holds it (SI units)."""
    e = source.heat_edges()
    labels = model.variables
    return {
        "counts": dict(red.counts),
        "quantile_levels": list(QUANTILES),
        "quantile_rtol": QUANTILE_RTOL,
        "objective": {"quantiles": red.objective_hist.quantiles(), "histogram": red.objective_hist.coarse(),
                      "n": red.objective_hist.n},
        "wear": {axle: {"quantiles": h.quantiles(), "histogram": h.coarse(), "n": h.n, "zero": h.nonpositive}
                 for axle, h in zip(model.axles, red.wear_hist)},
        "heat_maps": [{"x": labels[i], "y": labels[j], "x_edges": e[i].tolist(), "y_edges": e[j].tolist(),
                       "minimum": [[float(v) if np.isfinite(v) else None for v in row] for row in h]} for (i, j), h in zip(red.pairs, red.heat)],
    }
