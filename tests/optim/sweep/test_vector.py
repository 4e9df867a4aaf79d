"""The batch evaluator: casadi's algorithm per point, the point loop vectorised (four or eight points per
instruction); casadi's own numbers."""
import re
import subprocess

import casadi as ca
import numpy as np
import pytest

from optim.sweep import _compiled as compiled
from optim.sweep import _vector as vector

pytestmark = pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
# the vector widths this machine runs (an AVX-512 one runs AVX2's too), and the paths: 0 the scalar one
WIDTHS = [w for w in sorted(vector.ISAS) if w <= vector.vector_width()]
PATHS = [0, *WIDTHS]


@pytest.fixture(scope="module")
def libs():
    """The engine's own library folder (per user, as every run uses it): libraries are cached by the hash of
    their C source and flags, so a function is compiled once per machine, not once per test session; what is
    tested is the library, not its compiling (the cache itself: test_second_build_loads_the_cached_library,
    in a folder of its own)."""
    return compiled.cache_folder()


def every_operation(fmod: bool = True) -> ca.Function:
    """One output per operation the batch C writes (and a few of their combinations); ``fmod``: with
    fmod, which has no vector variant."""
    x, y = ca.SX.sym("x", 2), ca.SX.sym("y")
    a, b = x[0], x[1]
    e = [ca.sin(a) * y + 2, b ** 2, ca.if_else(a > y, ca.atan(b), ca.exp(y)), ca.fmax(a, y), ca.fmin(a, 0.3), 2 * b,
         1 / a, a ** 3, ca.fabs(y), ca.sign(a), ca.atan2(a, y), ca.sqrt(y), a ** y, ca.tanh(y), ca.cos(a) * ca.sin(a),
         ca.log(y), ca.tan(a / 4), ca.asin(a / 3), ca.acos(b / 3), ca.sinh(a), ca.cosh(b), ca.erf(a), ca.floor(3 * a),
         ca.ceil(3 * b), ca.fmod(3 * a, 0.7) if fmod else a, ca.hypot(a, b), ca.logic_and(a > 0, b < 0), ca.logic_or(a > 1, b > 1),
         ca.logic_not(a <= b), a == b, a != y, -a, ca.copysign(y, a), ca.log1p(y), ca.expm1(a), ca.asinh(a),
         ca.acosh(1 + y), ca.atanh(b / 3), ca.inf * (a > 1), ca.constpow(y, 2.5)]
    return ca.Function("every_op", [x, y], [ca.vertcat(*e), a * b])


def points(n: int = 1001):
    rng = np.random.default_rng(0)
    return rng.uniform(-2, 2, (n, 2)), rng.uniform(0.1, 3, n)


def vm(f, X, Y):
    """casadi's virtual machine over the points: the independent truth."""
    return [np.array(o).T for o in f.map(len(X))(X.T, Y[None, :])]


def close(a, b, rtol=1e-12):
    """Equal to rtol relative (absolute near 0), NaN where the other is NaN, inf where the other is."""
    both_nan = np.isnan(a) & np.isnan(b)
    same_inf = np.isinf(a) & (a == b)
    fin = ~both_nan & ~same_inf
    return bool(np.all(np.isfinite(a[fin]) & np.isfinite(b[fin])) and np.all(
        np.abs(a[fin] - b[fin]) <= rtol * np.maximum(np.abs(b[fin]), 1e-3)))


def batch(f, libs, path):
    """``f`` on the path ``path`` (0: scalar, else the vector width)."""
    return vector.BatchFunction(f, libs, vector=bool(path), width=path or None)


@pytest.mark.parametrize("path", PATHS)
def test_every_operation_gives_casadi_s_values(libs, path):
    f = every_operation(fmod=not path)
    X, Y = points()
    b = batch(f, libs, path)
    assert b.vector is bool(path) and b.width == max(path, 1)
    got = b(X, Y)
    for g, e in zip(got, vm(f, X, Y)):
        assert close(g, e, 1e-12 if path else 1e-15)


def test_scalar_path_gives_the_bits_of_casadi_s_generated_c(libs):
    f = every_operation()
    X, Y = points()
    got = vector.BatchFunction(f, libs, vector=False)(X, Y)[0]
    x, y = f.sx_in()
    C = compiled.CompiledFunction(ca.Function("first", [x, y], [f(x, y)[0]]), libs)(X, Y)
    assert np.array_equal(got, C, equal_nan=True)


@pytest.mark.parametrize("width", WIDTHS)
def test_the_vector_path_computes_a_register_of_points_per_instruction(libs, width):
    b = batch(every_operation(fmod=False), libs, width)
    code = subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(b.path)], capture_output=True, text=True).stdout
    register = {4: "ymm", 8: "zmm"}[width]
    divisions = [line for line in code.splitlines() if "vdivpd" in line]
    assert divisions and all(register in line for line in divisions) and "vdivsd" not in code  # none one at a time
    symbols = subprocess.run(["nm", "-D", str(b.path)], capture_output=True, text=True).stdout
    mvec = {4: "_ZGVdN4", 8: "_ZGVeN8"}[width]  # libmvec's AVX2 and AVX-512 variants
    assert f"{mvec}v_atan" in symbols and f"{mvec}vv_pow" in symbols


def test_the_vector_path_interleaves_independent_chains_in_a_valid_order():
    """Statements by level: each variable written once and before it is read, and two independent chains
    (casadi's algorithm: one after the other) interleaved; the values are casadi's."""
    x = ca.SX.sym("x", 2)
    a, b = x[0], x[1]
    for _ in range(6):
        a = a * a + 0.5
        b = ca.sin(b) * 2.0
    f = ca.Function("chains", [x], [a + b])
    lines = vector.loop_body(f, vector=True, width=4)[0]
    defined: set[str] = set()
    for line in lines:
        names = re.findall(r"\b[tr]\d+\b", line)
        if line.startswith("const vd "):
            assert names[0] not in defined
            assert set(names[1:]) <= defined, line
            defined.add(names[0])
        else:
            assert set(names) <= defined, line
    sines = [k for k, line in enumerate(lines) if "_ZGVdN4v_sin" in line]
    squares = [k for k, line in enumerate(lines) if "*" in line and "K(" not in line]
    assert len(sines) == 6 and min(sines) < max(squares) and min(squares) < max(sines)
    X = np.random.default_rng(1).uniform(-1, 1, (41, 2))
    got = vector.BatchFunction(f, compiled.cache_folder())(X)[0]
    assert close(got, np.array(f.map(len(X))(X.T)).T)


def divisions() -> ca.Function:
    """Quotients by constants (one a power of 2, one whose reciprocal is subnormal), three by one divisor and
    its reciprocal (casadi's own operation, ``OP_INV``)."""
    x = ca.SX.sym("x", 2)
    a, d = x[0], x[1]
    return ca.Function("divisions", [x], [ca.vertcat(a / 3.7, a / 0.25, a / 1e308, a / d, (a + 1) / d, a * a / d, 1 / d)])


def test_the_vector_path_divides_once_per_divisor():
    lines = vector.loop_body(divisions(), vector=True)[0]
    # 1/d once for its three quotients, a / 1e308 (1/1e308 is subnormal) and casadi's 1/d
    assert sum("/" in line for line in lines) == 3
    assert any(f"*K({(4.0).hex()})" in line for line in lines)  # a / 0.25 as a * 4, exactly
    assert sum("/" in line for line in vector.loop_body(divisions())[0]) == 7  # the scalar path: casadi's divisions


@pytest.mark.parametrize("width", WIDTHS)
def test_a_product_by_the_reciprocal_is_the_quotient_within_one_ulp(libs, width):
    f = divisions()
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.standard_cauchy(4000), rng.standard_cauchy(4000)])
    specials = [(0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (1.0, -0.0), (0.0, np.inf), (np.inf, np.inf), (np.inf, 2.0),
                (np.nan, 1.0), (1.0, np.nan), (-0.0, 3.0), (5e-324, 1.0), (1e300, 1e-300)]
    X = np.vstack([X, specials])
    with np.errstate(all="ignore"):  # numpy's quotients are the IEEE ones
        a, d = X[:, 0], X[:, 1]
        exact = np.column_stack([a / 3.7, a / 0.25, a / 1e308, a / d, (a + 1) / d, a * a / d, 1 / d])
    got = batch(f, libs, width)(X)[0]
    fin = np.isfinite(exact) & (exact != 0)
    assert np.all(np.abs(got[fin] - exact[fin]) <= np.spacing(np.abs(exact[fin])))
    assert np.array_equal(np.isnan(got), np.isnan(exact)) and np.array_equal(got[~fin & ~np.isnan(exact)],
                                                                          exact[~fin & ~np.isnan(exact)])
    assert np.array_equal(np.signbit(got[~np.isnan(exact)]), np.signbit(exact[~np.isnan(exact)]))  # -0 and -inf kept
    assert np.array_equal(got[:, 1], exact[:, 1], equal_nan=True)  # by a power of 2: the same bits


@pytest.mark.parametrize("path", PATHS)
def test_a_nan_or_inf_point_fails_alone(libs, path):
    x = ca.SX.sym("x", 2)
    r = ca.vertcat(x[0] + ca.atan(x[1]), ca.fabs(x[0] - x[1]) <= 1e-9, ca.sqrt(x[0]), ca.fmax(x[0], 0.0))
    f = ca.Function("check", [x], [r])
    X = np.tile([0.5, 0.25], (9, 1))
    X[3, 0], X[5, 1], X[7, 0] = np.nan, np.inf, -1.0
    got = batch(f, libs, path)(X)[0]
    assert close(got, np.array(f.map(9)(X.T)).T)
    assert np.isnan(got[3, 0]) and got[3, 1] == 0.0  # a NaN compares false: "not converged"
    assert got[3, 3] == 0.0  # fmax's C99 rule: the other argument
    assert np.isclose(got[5, 0], 0.5 + np.pi / 2) and got[5, 1] == 0.0
    assert np.isnan(got[7, 2])  # sqrt of a negative number stays NaN (no errno, no finite-math assumption)
    good = np.setdiff1d(np.arange(9), [3, 5, 7])
    assert np.all(np.isfinite(got[good])) and np.all(got[good] == got[0])  # the others untouched


@pytest.mark.parametrize("path", PATHS)
def test_strided_broadcast_and_threaded_inputs(libs, path):
    f = every_operation(fmod=not path)
    X, Y = points(501)
    b = batch(f, libs, path)
    plain = b(X, Y)
    Xt = np.asfortranarray(X)  # column-major: point stride 1
    out = [np.empty((len(X), 40)).T.copy().T, np.empty((len(X), 1))]  # a column-major output too
    assert all(np.array_equal(a, c, equal_nan=True) for a, c in zip(b(Xt, Y, threads=2, out=out), plain))
    one = b(X[7], Y)  # one point's x for every point
    assert np.array_equal(one[0], b(np.tile(X[7], (len(X), 1)), Y)[0], equal_nan=True)
    for k in (0, 3, 250, 500):  # a point's bits do not depend on its place in the batch
        alone = b(X[k:k + 1], Y[k:k + 1])
        assert all(np.array_equal(a[0], c[k], equal_nan=True) for a, c in zip(alone, plain))
    with pytest.raises(ValueError):
        b(X[:10], Y)


def test_second_build_loads_the_cached_library(tmp_path, monkeypatch):
    f = every_operation()
    first = vector.BatchFunction(f, tmp_path, vector=False)

    def no_compiler(*a, **k):
        raise AssertionError("compiled again")

    monkeypatch.setattr(subprocess, "run", no_compiler)
    assert vector.BatchFunction(f, tmp_path, vector=False).path == first.path


@pytest.mark.parametrize("path", PATHS)
def test_fmod_takes_the_scalar_path(libs, path):
    f = every_operation()
    assert batch(f, libs, path).vector is False
    assert batch(every_operation(fmod=False), libs, path).vector is bool(path)


def test_an_mx_function_is_refused():
    x = ca.MX.sym("x")
    with pytest.raises(ValueError, match="SX Function"):
        vector.loop_body(ca.Function("mx", [x], [ca.sin(x)]))


def test_scalar_path_when_forced(monkeypatch):
    vector.vector_width.cache_clear()
    monkeypatch.setenv("TYREWEAR_SCALAR", "1")
    try:
        assert vector.vector_path() is False and vector.vector_width() == 0
    finally:
        monkeypatch.delenv("TYREWEAR_SCALAR")
        vector.vector_width.cache_clear()


@pytest.mark.skipif(8 not in WIDTHS, reason="no AVX-512 on this machine")
def test_the_widest_register_unless_capped(monkeypatch):
    assert vector.vector_width() == 8 and vector.BatchFunction(every_operation(fmod=False), compiled.cache_folder()).width == 8
    vector.vector_width.cache_clear()
    monkeypatch.setenv("TYREWEAR_VECTOR_WIDTH", "4")
    try:
        assert vector.vector_width() == 4
    finally:
        monkeypatch.delenv("TYREWEAR_VECTOR_WIDTH")
        vector.vector_width.cache_clear()
