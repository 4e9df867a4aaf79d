"""Newton-solved route stations (saturating tyres, exact kinematics, two-track) evaluated at speed.

Every station first takes the fixed-step Newton solve of ``models._route_newton``
(one casadi Function of a station, mapped over all stations in casadi's virtual
machine, or compiled to C with the stations' loop innermost and vectorised, on
both cores); each station's result is checked (residual, last step, branch:
``models._route_newton.converged``, and every output a number) and the stations
that fail it are solved again by five Newton steps, then by the robust homotopy
of ``models.route.stations_function``. The values returned are those of the
robust solve to the solver's precision, at every station.
"""
from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import casadi as ca
import numpy as np

from models import _route_newton as route_newton
from models._route_newton import Steps
from models.axles import TyreSetup
from models.route import PARAM_INPUTS, STATION_INPUTS, STATION_OUTPUTS, TOTALS, stations_function
from optim.runtime._caches import Store
from optim.sweep._vector import BatchFunction

# compiled C pays off once a tyre setup's stations solved in casadi's virtual machine (about 20 to 40 us a
# station on one core) would cost more than the compiler (gcc at -O3 on the vectorised loop: several
# seconds, the two-track on Magic Formula tyres the longest): a route this long, or this many stations
# over repeated evaluations (an optimum, its scans and checks evaluate a duty cycle hundreds of times).
# A run never compiles on its own: the C source and library go into a temporary folder outside the run
# folder, and a run writes nowhere else. ``AUTO_COMPILE = True`` (the Python API, benchmarks) lets
# ``station_values(compiled=None)`` compile past these sizes.
AUTO_COMPILE = False
COMPILE_MIN = 200_000
COMPILE_AFTER = 500_000
# process state, not a cache (the Python API's, AUTO_COMPILE on): tyre setup -> stations solved in the virtual
# machine so far, where compiling starts to pay; a run (AUTO_COMPILE off) never writes it
_SOLVED: dict = {}


THREADS = 2  # the compiled stations' threads: the route split in halves, each on one core


@cache  # pure memo: a library compiled from its arguments' content, only outside a run (AUTO_COMPILE)
def compiled_station_function(setup: TyreSetup, steps: Steps = route_newton.STEPS,
                              outputs: tuple[str, ...] | None = None) -> BatchFunction:
    """``models._route_newton.station_function`` compiled to C with the loop over the stations innermost
    (``optim.sweep._vector.BatchFunction``: eight stations at a time on AVX-512, four on AVX2, the transcendental
    functions by glibc's libmvec), built in a private temporary directory that is removed once the library is loaded."""
    with tempfile.TemporaryDirectory() as folder:
        return BatchFunction(route_newton.station_function(setup, steps, outputs), cache_dir=Path(folder))


@cache  # pure memo: a library compiled from its arguments' content, only outside a run (AUTO_COMPILE)
def compiled_straight_function(n_axles: int) -> BatchFunction:
    """``models._route_newton.straight_station_function`` compiled as ``compiled_station_function``."""
    with tempfile.TemporaryDirectory() as folder:
        return BatchFunction(route_newton.straight_station_function(n_axles), cache_dir=Path(folder))


def compile_stations(setup: TyreSetup, n_axles: int, outputs: tuple[str, ...] | None = None) -> None:
    """Build the compiled libraries that ``station_values(..., compiled=True, outputs=outputs)`` calls (the
    first schedule's stations and the straights), so that no later call compiles."""
    compiled_station_function(setup, route_newton.first_steps(setup), outputs)
    compiled_straight_function(n_axles)


def batch_values(f: BatchFunction, names: list[str], sizes: list[int], args: list, rows: list[np.ndarray],
                 threads: int = THREADS, tail: tuple = ()) -> dict:
    """``f``'s outputs ``names`` (numpy, per output sizes[j] x n, as casadi's map gives them) at the stations
    ``rows`` (k x n each, a station's input a column), with the vehicle's ``args`` (and the inputs ``tail``
    after the stations') shared by every station; ``threads`` halves of the route run in parallel (the
    compiled call releases the GIL)."""
    n = rows[0].shape[1]
    res = [np.empty((m, n)) for m in sizes]  # station innermost: each output row contiguous
    f(*_shared(args), *[np.ascontiguousarray(r[0]) if r.shape[0] == 1 else r.T for r in rows], *_shared(tail),
      threads=threads, out=[r.T for r in res])
    return dict(zip(names, res))


def _shared(args: Sequence) -> list[float | np.ndarray]:
    """Inputs every station shares, as ``BatchFunction`` broadcasts them (a number, or a station's values)."""
    flat = [np.asarray(a, float).ravel() for a in args]
    return [float(a[0]) if a.size == 1 else a for a in flat]


@cache  # pure memo: a library compiled from its arguments' content, only outside a run (AUTO_COMPILE)
def compiled_warm_function(setup: TyreSetup) -> BatchFunction:
    """``models._route_newton.warm_function`` compiled as ``compiled_station_function``."""
    with tempfile.TemporaryDirectory() as folder:
        return BatchFunction(route_newton.warm_function(setup), cache_dir=Path(folder))


@cache  # pure memo: whether this machine has gcc
def can_compile() -> bool:
    return shutil.which("gcc") is not None


def _compiling(setup: TyreSetup, n: int, compiled: bool | None) -> bool:
    if compiled is None:
        compiled = AUTO_COMPILE and (n >= COMPILE_MIN or _SOLVED.get(setup, 0) >= COMPILE_AFTER) and can_compile()
    if not compiled and AUTO_COMPILE:  # counted only where it can decide: a run (AUTO_COMPILE off) changes no module state
        _SOLVED[setup] = _SOLVED.get(setup, 0) + n
    return bool(compiled)


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _mapped(setup: TyreSetup, n: int, steps: Steps, threads: int, outputs: tuple[str, ...] | None) -> ca.Function:
    """The stations in casadi's virtual machine."""
    if threads == 1:  # the vehicle's inputs shared, not repeated per station (``evaluate``)
        f = route_newton.station_function(setup, steps, outputs)
        return f.map(f"{f.name()}_{n}", "serial", n, list(range(len(PARAM_INPUTS))), [])
    return route_newton.stations_function(setup, n, steps, "thread", outputs)


def evaluate(f: ca.Function, inputs: list) -> dict:
    """``f``'s outputs (numpy, casadi's shapes) at ``inputs`` given in their full shapes (a mapped Function's
    shared inputs at their own size): written by casadi straight into numpy buffers, without converting each
    output through a casadi matrix (that took as long as the compiled stations themselves)."""
    buf, run = f.buffer()
    held = []
    for i, a in enumerate(inputs):
        a = np.ascontiguousarray(np.asarray(a, float).T).ravel()  # casadi stores column by column
        if a.size != f.sparsity_in(i).numel():
            raise ValueError(f"input {f.name_in(i)}: {a.size} numbers for {f.sparsity_in(i).numel()}")
        held.append(a)
        buf.set_arg(i, memoryview(a))  # type: ignore[call-arg, arg-type]  # the buffer's size is its own
    out = {}
    for j in range(f.n_out()):
        rows, cols = f.sparsity_out(j).shape
        res = np.empty((cols, rows))
        buf.set_res(j, memoryview(res))  # type: ignore[call-arg, arg-type]
        out[f.name_out(j)] = res.T
    run()
    return out


def station_values(setup: TyreSetup, n_axles: int, args: list, rows: list, compiled: bool | None = None,
                   steps: Steps | None = None, threads: int | None = None, outputs: tuple[str, ...] | None = None) -> dict:
    """``models.route.stations_function(n_axles, n, setup)``'s outputs (numpy, per axle n_axles x n) at
    the stations ``rows`` (curvature, speed, acceleration, crossfall, grade; 1 x n each), with ``args``
    the PARAM_INPUTS (``models.route.param_args``); and ``fast``, per station whether the fixed-step
    solve held (else the homotopy's values). ``compiled``: None compiles (with ``AUTO_COMPILE`` set, where gcc is available) for
    a route of at least COMPILE_MIN stations or once COMPILE_AFTER stations of this setup have been
    solved; ``steps``: the fixed solve's Newton steps (``models._route_newton.station_function``), None for the
    first schedule and then STEPS where it fails; ``threads``: the compiled stations' threads (None: THREADS), or
    casadi's threaded map in its virtual machine (None: 1); ``outputs``:
    only these (and ``residual``).

    Only the stations in a bend or on a crossfall are solved: on a flat straight every model has zero slip and
    no traction to hold a turn, so there the steady state is zero and only the route's own tractive force
    acts (``models._route_newton.straight_function``)."""
    rows = [np.atleast_2d(np.asarray(r, float)) for r in rows]
    n = rows[0].shape[1]
    bent = np.flatnonzero((rows[0][0] != 0) | (rows[3][0] != 0))
    compiled = _compiling(setup, bent.size, compiled)
    if bent.size == n:
        return _newton_values(setup, n_axles, args, rows, compiled, steps, threads, outputs)
    if compiled:
        f = route_newton.straight_station_function(n_axles)
        straight = batch_values(compiled_straight_function(n_axles), f.name_out(), [n_axles, n_axles], args, rows,
                                threads or THREADS)
    else:
        straight = evaluate(route_newton.straight_function(n_axles, n), [np.array(a, float) for a in args] + rows)
    names = (outputs or STATION_OUTPUTS) + ("residual",)
    out = {k: straight[k] if k in straight else np.zeros((1 if k in ("steer", "beta", "residual") else n_axles, n))
           for k in names}
    out["fast"] = np.ones(n, bool)
    if bent.size:
        solved = _newton_values(setup, n_axles, args, [r[:, bent] for r in rows], compiled, steps, threads, outputs)
        for k, v in solved.items():
            out[k][..., bent] = v
    return out


def _newton_values(setup: TyreSetup, n_axles: int, args: list, rows: list[np.ndarray], compiled: bool,
                   steps: Steps | None, threads: int | None, outputs: tuple[str, ...] | None) -> dict:
    """Every station by the first schedule (``models._route_newton.first_steps``, or ``steps``), the stations
    that fail the check by STEPS (unless ``steps`` is given), those that fail again by the homotopy."""
    schedules = (steps,) if steps is not None else (route_newton.first_steps(setup), route_newton.STEPS)
    out = _fixed_steps(setup, args, rows, schedules[0], compiled, threads, outputs)
    fast = _held(out)
    for later in schedules[1:]:
        bad = np.flatnonzero(~fast)
        if not bad.size:
            break
        # few stations: casadi's virtual machine, not another compiled library
        again = _fixed_steps(setup, args, [r[:, bad] for r in rows], later, False, 1, outputs)
        held = _held(again)
        for k, v in again.items():
            out[k][:, bad[held]] = v[:, held]
        fast[bad[held]] = True
    bad = np.flatnonzero(~fast)
    if bad.size:
        g = stations_function(n_axles, int(bad.size), setup)
        for k, v in zip(g.name_out(), g(*args, *[r[:, bad] for r in rows])):
            if k in out:
                out[k][:, bad] = np.array(v)
    out["fast"] = fast
    return out


def _fixed_steps(setup: TyreSetup, args: list, rows: list[np.ndarray], steps: Steps, compiled: bool,
                 threads: int | None, outputs: tuple[str, ...] | None) -> dict:
    """``models._route_newton.station_function``'s outputs (numpy, casadi's shapes) at every station: compiled
    (``threads`` None: THREADS), or in casadi's virtual machine (``threads`` None: 1; more: casadi's
    threaded map)."""
    if compiled:
        f = route_newton.station_function(setup, steps, outputs)
        return batch_values(compiled_station_function(setup, steps, outputs), f.name_out(),
                            [f.nnz_out(j) for j in range(f.n_out())], args, rows, threads or THREADS)
    n = rows[0].shape[1]
    threads = threads or 1
    f = _mapped(setup, n, steps, threads, outputs)
    if threads == 1:
        return evaluate(f, [np.array(a, float) for a in args] + rows)
    return {k: np.array(v) for k, v in zip(f.name_out(), f(*args, *rows))}


def _held(out: dict) -> np.ndarray:
    """Per station whether the fixed steps held (``models._route_newton.converged``) and every output is a
    number (a NaN that the residual's largest entry would hide is refused too); pops the checks."""
    fast = route_newton.converged(out["residual"].ravel(), out.pop("branch").ravel(), out.pop("step").ravel())
    for v in out.values():
        fast &= np.isfinite(v).all(axis=0)
    return fast


def warm_station_values(setup: TyreSetup, n_axles: int, args: list, rows: list, start: np.ndarray) -> dict:
    """``station_values(..., outputs=("beta", "steer"))`` from ``start`` (2 x n: beta, delta of a nearby
    design's steady state) by ``models._route_newton.warm_function`` (compiled as ``station_values`` decides
    with ``compiled=None``); the stations that fail the check are solved by ``station_values`` from the
    linear start (and so, if need be, the homotopy)."""
    rows = [np.atleast_2d(np.asarray(r, float)) for r in rows]
    n = rows[0].shape[1]
    start = np.asarray(start, float)
    if _compiling(setup, n, None):
        g = route_newton.warm_function(setup)
        out = batch_values(compiled_warm_function(setup), g.name_out(), [1] * g.n_out(), args, rows + [start],
                           tail=(0.0,))
    else:
        out = evaluate(_warm_mapped(setup, n), [np.array(a, float) for a in args] + rows + [start, 0.0])
    fast = _held(out)
    bad = np.flatnonzero(~fast)
    if bad.size:
        cold = station_values(setup, n_axles, args, [r[:, bad] for r in rows], outputs=("beta", "steer"))
        for k in ("beta", "steer", "residual"):
            out[k][:, bad] = cold[k]
        fast[bad] = cold["fast"]
    out["fast"] = fast
    return out


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _warm_mapped(setup: TyreSetup, n: int) -> ca.Function:
    f = route_newton.warm_function(setup)
    k = len(PARAM_INPUTS) + len(STATION_INPUTS)
    return f.map(f"{f.name()}_{n}", "serial", n, list(range(len(PARAM_INPUTS))) + [k + 1], [])  # keep: shared


class _StationSolve(ca.Callback):
    """(PARAM_INPUTS..., STATION_INPUTS...) -> (z = (beta, delta) 2 x n, residual 1 x n) by ``station_values``:
    numbers only (no derivatives; the graph of ``route_function`` differentiates through its polish)."""

    def __init__(self, setup: TyreSetup, n_axles: int, n: int) -> None:
        ca.Callback.__init__(self)
        self.setup, self.n_axles, self.n = setup, n_axles, n
        self.memo: dict[bytes, list[ca.DM]] = {}
        self.last: np.ndarray | None = None  # (beta, delta) at every station of the last design solved
        self.template = route_newton.station_function(setup)
        self.construct(f"route_station_solve_{n}", {})

    def get_n_in(self) -> int:
        return self.template.n_in()

    def get_n_out(self) -> int:
        return 2

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        s = self.template.sparsity_in(i)
        return ca.Sparsity.dense(1, self.n) if i >= len(PARAM_INPUTS) else ca.Sparsity.dense(s.size1(), s.size2())

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(2 if i == 0 else 1, self.n)

    def eval(self, arg: Sequence[ca.DM]) -> list[ca.DM]:
        # remembered by the inputs' bytes: a scan's objective and its residual check (and the verdict's
        # scan of the same grid) ask for the same designs' stations
        arrays = [a.full() for a in arg]
        key = b"".join(a.tobytes() for a in arrays)
        if key not in self.memo:
            k = len(PARAM_INPUTS)
            if self.last is None:
                out = station_values(self.setup, self.n_axles, arrays[:k], arrays[k:], outputs=("beta", "steer"))
            else:  # from the last design's steady state: an optimiser's designs follow one another closely
                out = warm_station_values(self.setup, self.n_axles, arrays[:k], arrays[k:], self.last)
            self.last = np.vstack([out["beta"], out["steer"]])
            if not np.all(out["residual"] < route_newton.RESIDUAL_TOL):
                self.last = None  # a start without a steady state at every station: the next design starts cold
            if len(self.memo) >= MEMO_SIZE:
                self.memo.pop(next(iter(self.memo)))
            self.memo[key] = [ca.DM(np.vstack([out["beta"], out["steer"]])), ca.DM(out["residual"])]
        return self.memo[key]


MEMO_SIZE = 1024  # designs remembered per route and load case


# What the duty cycle's graph differentiates exactly through the stations' solve, and the Hessian IPOPT then
# takes (``HESSIAN``): ``hessian`` two Newton steps from the solve (value, gradient and Hessian exact),
# ``gradient`` one step through the Jacobian at the solve held constant (value and gradient exact, first
# derivatives of the residual only; IPOPT's limited-memory Hessian), ``rootfinder`` casadi's
# rootfinder from the solve (implicit-function-theorem derivatives of every order). The optimum is the same;
# ``gradient`` reaches it in well under half the time (benchmarks/duty_cycle.py): no second derivatives of
# the Newton graph, and one step of it instead of two.
DERIVATIVES = "gradient"
HESSIAN = {"hessian": "exact", "rootfinder": "exact", "gradient": "limited-memory"}


def route_function(setup: TyreSetup, n_axles: int, n: int, derivatives: str | None = None,
                   stations: Store | StationFunctions | None = None) -> ca.Function:
    """``models.route.route_function(n_axles, n, setup)`` (per-axle TOTALS and the largest station residual)
    with its stations solved by ``station_values``, derivatives through the solve by ``derivatives``
    (``DERIVATIVES`` if None): Newton steps of ``models._route_newton.polish_function`` from the solve, or
    casadi's rootfinder started there.

    A station without a steady state (its homotopy's residual above ``models._route_newton.RESIDUAL_TOL``)
    is not polished: its values and residual are the homotopy's, as in ``models.route.route_function``.

    ``stations``: the owner's store (``optim.runtime._caches.Caches.stations``, or a problem's ``StationFunctions`` on it)
    that keeps the function, and with it its station solve's memo and warm start, for every problem built on it;
    None: one of its own, whose
    station solve lives as long as the returned Function's Python object (hold it while a graph built on it
    is called: casadi holds a Callback by a weak reference)."""
    derivatives = derivatives or DERIVATIVES
    return (stations if stations is not None else Store(1)).get(
        ("route", setup, n_axles, n, derivatives), lambda: _route_function(setup, n_axles, n, derivatives))


@dataclass
class StationFunctions:
    """The station functions one problem's graph calls: taken from its owner's store (``optim.runtime._caches.Caches.stations``,
    shared by a run's problems) and held here too, so that the store emptying at its limit never frees a station
    solve this graph still calls. ``get`` as ``Store.get``."""

    store: Store = field(default_factory=lambda: Store(64))
    held: list[ca.Function] = field(default_factory=list)

    def get(self, key: Hashable, build: Callable[[], ca.Function]) -> ca.Function:
        f = self.store.get(key, build)
        if not any(f is g for g in self.held):
            self.held.append(f)
        return f


def kept(f: ca.Function, solve: ca.Callback) -> ca.Function:
    """``f``, holding ``solve``: casadi holds a Callback by a weak reference, so it lives as long as ``f``'s
    Python object does (kept by its owner's store, ``optim.runtime._caches``)."""
    f.station_solve = solve
    return f


def _route_function(setup: TyreSetup, n_axles: int, n: int, derivatives: str) -> ca.Function:
    solve = _StationSolve(setup, n_axles, n)
    inner = [ca.MX.sym(solve.name_in(i), solve.sparsity_in(i)) for i in range(solve.n_in())]
    frozen = ca.Function(f"route_station_start_{n}", inner, solve.call(inner), {"is_diff_in": [False] * len(inner),
                                                                               "is_diff_out": [False, False]})
    ins = [ca.MX.sym(solve.name_in(i), solve.sparsity_in(i)) for i in range(solve.n_in())]
    z, r_solve = frozen(*ins)
    keep = r_solve >= route_newton.RESIDUAL_TOL
    ds = ca.MX.sym("ds", 1, n)
    k = len(PARAM_INPUTS)
    if derivatives == "gradient":  # one step through the Jacobian at the solve, held constant
        # the vehicle's inputs shared by the mapped stations and the totals summed by the map itself: no
        # per-station copies of the inputs or n-wide outputs in the graph IPOPT's derivatives are built from
        jac = route_newton.jacobian_function(setup)
        jac = jac.map(f"{jac.name()}_{n}", "serial", n, list(range(1, 1 + k)), [])
        inner = [ca.MX.sym(jac.name_in(i), jac.sparsity_in(i)) for i in range(jac.n_in())]
        held = ca.Function(f"route_station_jacobian_{n}", inner, [jac(*inner)],
                           {"is_diff_in": [False] * len(inner), "is_diff_out": [False]})
        polish = route_newton.weighted_polish_function(setup)
        polish = polish.map(f"{polish.name()}_{n}", "serial", n, list(range(k)), [0, 1, 2])
        res = dict(zip(polish.name_out(), polish(*ins, z, keep, held(z, *ins), ds)))
        outs = [res[key] for key in TOTALS] + [ca.mmax(res["residual"])]
        return kept(ca.Function(f"route_newton_{n}", ins + [ds], outs,
                                [_io(key) for key in PARAM_INPUTS + STATION_INPUTS] + ["ds"], list(TOTALS) + ["residual"]),
                    solve)
    if derivatives == "rootfinder":
        z = _rootfinder(setup).map(n)(z, *ins)
    polish = route_newton.polish_function(setup, 0 if derivatives == "rootfinder" else route_newton.POLISH_STEPS).map(n)
    res = dict(zip(polish.name_out(), polish(*ins, z, keep)))
    outs = [ca.mtimes(res[key], ds.T) for key in TOTALS] + [ca.mmax(res["residual"])]
    return kept(ca.Function(f"route_newton_{n}", ins + [ds], outs,
                            [_io(key) for key in PARAM_INPUTS + STATION_INPUTS] + ["ds"], list(TOTALS) + ["residual"]), solve)


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _rootfinder(setup: TyreSetup) -> ca.Function:
    """(start z, PARAM_INPUTS..., STATION_INPUTS...) -> the station's steady state z = (beta, delta) by casadi's
    Newton rootfinder on the station's equilibrium residual (``models._route_newton.residual_function``)."""
    r = route_newton.residual_function(setup)
    return ca.rootfinder("route_station_root", "newton", r, {"abstol": 1e-14, "error_on_fail": False})


def _io(k: str) -> str:
    return "steer_gain" if k == "steer" else k
