"""The compiled evaluator: casadi's own numbers, compiled once per user and source, then loaded."""
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from optim.sweep import _compiled as compiled


def small_function():
    d, v = ca.SX.sym("d", 2), ca.SX.sym("v")
    return ca.Function("small", [d, v], [ca.vertcat(d[0] * ca.sin(v) + d[1] ** 2, ca.exp(-d[1] * v))])


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_second_build_loads_the_cached_library_without_compiling(tmp_path, monkeypatch):
    monkeypatch.setenv("TYREWEAR_CACHE", str(tmp_path / "cache"))
    f = small_function()
    first = compiled.CompiledFunction(f)
    assert first.path.parent == tmp_path / "cache" and first.path.exists()

    def no_compiler(*a, **k):
        raise AssertionError("compiled again")

    monkeypatch.setattr(subprocess, "run", no_compiler)
    second = compiled.CompiledFunction(f)
    assert second.path == first.path
    D = np.random.default_rng(0).uniform(-1, 1, (7, 2))
    V = np.linspace(0.1, 2.0, 7)
    expected = np.array(f.map(7)(D.T, V[None, :])).T  # casadi's virtual machine
    assert np.array_equal(second(D, V), expected)


def test_cache_folder_follows_xdg(monkeypatch, tmp_path):
    monkeypatch.delenv("TYREWEAR_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert compiled.cache_folder() == tmp_path / "tyrewear" / "compiled"


RACE_SOURCE = "double twice(double x) { return 2 * x; }\n"


def _racing_build(folder, barrier):
    barrier.wait()  # every compile starts together: the library is not there yet for any of them
    return compiled.shared_library("race", RACE_SOURCE, folder)


def _assert_one_whole_library(folder, libs):
    import ctypes

    assert len(set(libs)) == 1
    lib = ctypes.CDLL(str(libs[0]))
    lib.twice.restype, lib.twice.argtypes = ctypes.c_double, [ctypes.c_double]
    assert lib.twice(3.5) == 7.0
    assert sorted(p.name for p in folder.iterdir()) == [libs[0].name]  # no source or partial library left behind


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_threads_compiling_one_library_at_once_each_get_it_whole(tmp_path):
    """The compiled cache is shared by every thread and process of the user (two runs at once, a Dask
    worker's threads): racing compiles of one source never share a file and leave one whole library."""
    import threading
    from concurrent.futures import ThreadPoolExecutor

    barrier = threading.Barrier(4)
    with ThreadPoolExecutor(4) as pool:
        libs = list(pool.map(lambda _: _racing_build(tmp_path, barrier), range(4)))
    _assert_one_whole_library(tmp_path, libs)


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_processes_compiling_one_library_at_once_each_get_it_whole(tmp_path):
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    barrier, results = ctx.Barrier(3), ctx.Queue()
    procs = [ctx.Process(target=lambda: results.put(str(_racing_build(tmp_path, barrier)))) for _ in range(3)]
    for proc in procs:
        proc.start()
    libs = [Path(results.get(timeout=120)) for _ in procs]
    for proc in procs:
        proc.join(30)
    assert [proc.exitcode for proc in procs] == [0, 0, 0]
    _assert_one_whole_library(tmp_path, libs)
