"""The compiled evaluator: casadi's own numbers, compiled once per user and source, then loaded."""
import subprocess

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
