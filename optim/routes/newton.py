"""Newton-solved route stations (saturating tyres, exact kinematics, two-track) evaluated at speed.

Every station first takes the vectorised fixed-step Newton solve of
``models.route_newton`` (one casadi Function mapped over all stations, compiled
to C for long routes); each station's result is checked (residual, last step,
branch: ``models.route_newton.converged``) and the stations that fail it are
solved again by the robust homotopy of ``models.route.stations_function``. The
values returned are those of the robust solve to the solver's precision, at
every station.
"""
from __future__ import annotations

import shutil
import tempfile
from functools import cache

import casadi as ca
import numpy as np

from models import route_newton
from models.route import stations_function

COMPILE_MIN = 20_000  # stations: a shorter route is quicker in casadi's virtual machine than compiled
COMPILE_FLAGS = ["-O1"]  # -O2 builds the Magic Formula graph about twice as slowly for no faster code


@cache
def compiled_station_function(setup, steps: int = route_newton.STEPS) -> ca.Function:
    """``models.route_newton.station_function`` compiled to C by casadi's jit (gcc): built in a private
    temporary directory that is removed once the library is loaded."""
    f = route_newton.station_function(setup, steps)
    with tempfile.TemporaryDirectory() as folder:
        opts = {"jit": True, "compiler": "shell", "jit_name": "route_newton", "jit_cleanup": False,
                "jit_options": {"flags": COMPILE_FLAGS, "directory": folder + "/", "cleanup": False, "verbose": False}}
        return ca.Function(f"{f.name()}_c", f.sx_in(), f(*f.sx_in()), f.name_in(), f.name_out(), opts)


def can_compile() -> bool:
    return shutil.which("gcc") is not None


@cache
def _mapped(setup, n: int, compiled: bool, steps: int) -> ca.Function:
    if compiled:
        return compiled_station_function(setup, steps).map(n)
    return route_newton.stations_function(setup, n, steps)


def station_values(setup, n_axles: int, args, rows, compiled: bool | None = None,
                   steps: int = route_newton.STEPS) -> dict:
    """``models.route.stations_function(n_axles, n, setup)``'s outputs (numpy, per axle n_axles x n) at
    the stations ``rows`` (curvature, speed, acceleration, crossfall, grade; 1 x n each), with ``args``
    the PARAM_INPUTS (``models.route.param_args``); and ``fast``, per station whether the fixed-step
    solve held (else the homotopy's values). ``compiled``: None compiles for routes of at least
    COMPILE_MIN stations where gcc is available; ``steps``: the fixed solve's Newton steps."""
    rows = [np.atleast_2d(np.asarray(r, float)) for r in rows]
    n = rows[0].shape[1]
    if compiled is None:
        compiled = n >= COMPILE_MIN and can_compile()
    f = _mapped(setup, n, bool(compiled), steps)
    out = {k: np.array(v) for k, v in zip(f.name_out(), f(*args, *rows))}
    fast = route_newton.converged(out["residual"].ravel(), out.pop("branch").ravel(), out.pop("step").ravel())
    bad = np.flatnonzero(~fast)
    if bad.size:
        g = stations_function(n_axles, int(bad.size), setup)
        for k, v in zip(g.name_out(), g(*args, *[r[:, bad] for r in rows])):
            out[k][:, bad] = np.array(v)
    out["fast"] = fast
    return out
