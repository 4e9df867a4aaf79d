"""The steering lock at the route stations, as constraints of the duty cycle's IPOPT.

At a curved station the steady state of the curve (at the station's speed, on its crossfall, with the
traction where the route's ``longitudinal`` block puts it: the convention of the route refusal and of
the widening, ``optim.core._steering_lock``) has a steering input delta_ref(d), a function of the design d
through the station's solve - the closed form of the small-angle linear model, or the Newton solve of
``optim.routes._newton`` (exact kinematics, two-track, saturating tyres) with its exact derivatives.
Each locked axle's inner road wheel then turns to ``optim.core._steering_lock.lock_rows`` of it, and
``|angle| <= lock`` is a constraint.

**Which stations.** A route has thousands of curved stations, a few of which come near a lock.
Stations with the same curvature, speed and crossfall need the same angle and are one constraint
(acceleration and grade act along the path: the steer does not depend on them). A station is
a candidate when, at any of the screening designs (the start, the centre and the corners of the
design box, or ``SCREEN_POINTS`` scrambled-Sobol points in it past ``CORNERS_MAX`` variables), the
need of some locked axle reaches ``SCREEN`` of its lock; the candidates are the constraints. Screening
proves nothing between the screening designs, so after each IPOPT solve every curved station is
checked at the optimum (``violations``): one beyond a lock joins the constraints and IPOPT solves
again from there (at most ``ROUNDS`` times). The optimum returned meets the lock at every station;
a local optimum of the problem with fewer constraints that meets them all is a local optimum of the
problem with all of them (its feasible set is a subset), so the answer is the full problem's.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models import _route_newton as route_newton
from models.axles import TyreSetup
from models.route import PARAM_INPUTS, newton_station_function, param_args, stations_function
from models.vehicle import Vehicle, VehicleParams
from optim.core._design import design_function, vehicle_at
from optim.core._sobol import sobol
from optim.core._steering_lock import has_lock, lock_excess, lock_rows, route_drive, station_steer
from optim.routes import Route, distinct_rows
from optim.routes import _newton as newton
from optim.routes._loadcases import LoadCase
from optim.routes._spec import LongitudinalSpec
from optim.runtime._caches import Store

if TYPE_CHECKING:
    from collections.abc import Sequence

    from numpy.typing import ArrayLike

    from optim.study import Variable

SCREEN = 0.8  # a station whose need reaches this fraction of a lock at a screening design is a constraint
CORNERS_MAX = 4  # design variables up to which the box's corners are screened (2^4 = 16 designs)
SCREEN_POINTS = 16
ROUNDS = 4  # re-solves adding stations found beyond a lock at the optimum
TOL = 1e-7  # rad: a station this far beyond a lock at an optimum joins the constraints
MARGIN = 5e-8  # rad: the constraint's bound inside the lock, so that IPOPT's relaxed bounds (1e-8) end within it


@dataclass
class Stations:
    """The lock's stations of one route and load case: unique (curvature, speed, crossfall) rows, and those
    constrained."""

    route: str
    case: str
    vehicle: Vehicle  # the load case's vehicle (not at a design)
    curvature: np.ndarray
    speed: np.ndarray
    drive: np.ndarray
    crossfall: np.ndarray
    constrained: list = field(default_factory=list)  # indices into curvature / speed / crossfall


def stations(route: Route, lc: LoadCase, longitudinal: LongitudinalSpec) -> Stations | None:
    """The distinct curved (curvature, speed, crossfall) rows of ``route`` for load case ``lc`` (None: no lock or
    no curve)."""
    if not has_lock(lc.vehicle):
        return None
    curved = route.curvature != 0
    if not curved.any():
        return None
    (kappa, speed, crossfall), _ = distinct_rows(
        [route.curvature[curved], route.speed[curved], np.asarray(route.crossfall)[curved]], curved[curved])
    return Stations(route.name, lc.name, lc.vehicle, kappa, speed, route_drive(lc.vehicle, longitudinal), crossfall)


def excess(st: Stations, variables: tuple[Variable, ...], x: ArrayLike) -> np.ndarray:
    """Per station at design x: the largest needed inner angle over the lock of any axle, minus 1."""
    v = vehicle_at(st.vehicle, variables, np.asarray(x, float))
    return lock_excess(v, station_steer(v, st.curvature, st.speed, st.drive, st.crossfall))


def screening_designs(lower: np.ndarray, upper: np.ndarray, x0: np.ndarray, seed: int = 0) -> np.ndarray:
    """The designs the stations are screened at: the start, the box's centre and corners (or Sobol points)."""
    m = len(x0)
    if m <= CORNERS_MAX:
        corners = np.array(np.meshgrid(*[[0.0, 1.0]] * m, indexing="ij")).reshape(m, -1).T
    else:
        corners = sobol(m, 2 ** int(np.log2(SCREEN_POINTS)), seed)  # qmc.Sobol(m, seed=seed).random_base2's points
    return np.vstack([x0, 0.5 * (lower + upper), lower + corners * (upper - lower)])


def screen(st: Stations, variables: tuple[Variable, ...], designs: np.ndarray) -> None:
    """Constrain the stations whose need reaches SCREEN of a lock at any of ``designs``."""
    worst = np.max([excess(st, variables, x) for x in designs], axis=0)
    st.constrained = sorted(set(st.constrained) | set(np.flatnonzero(worst >= SCREEN - 1.0).tolist()))


def violations(st: Stations, variables: tuple[Variable, ...], x: ArrayLike) -> list[int]:
    """Stations not yet constrained that are beyond a lock at design x."""
    # over the largest lock: an excess of TOL / lock_max is at most TOL [rad] beyond any axle's lock
    lock_max = max(np.radians(a.max_steer_deg) for a in st.vehicle.axles if a.max_steer_deg is not None and a.steer != 0)
    bad = np.flatnonzero(excess(st, variables, x) > TOL / lock_max)
    return [int(k) for k in bad if k not in st.constrained]


def steer_function(setup: TyreSetup, n_axles: int, n: int, derivatives: str = "hessian",
                   stations: Store | newton.StationFunctions | None = None) -> ca.Function:
    """(PARAM_INPUTS..., STATION_INPUTS... as 1 x n rows) -> the steering input delta_ref (1 x n) of each station,
    with exact derivatives: the closed form (linear tyres, small-angle), else the Newton solve of
    ``optim.routes._newton``, differentiated as the route totals are (``optim.routes._newton.DERIVATIVES``):
    ``gradient`` one Newton step through the Jacobian at the solve, held constant (exact value and gradient,
    for IPOPT's limited-memory Hessian), otherwise ``models._route_newton.polish_function``'s two steps (exact
    Hessian too). ``stations``: the owner's store that keeps it (``optim.routes._newton.route_function``'s)."""
    return (stations if stations is not None else Store(1)).get(
        ("steer", setup, n_axles, n, derivatives), lambda: _steer_function(setup, n_axles, n, derivatives))


def _steer_function(setup: TyreSetup, n_axles: int, n: int, derivatives: str) -> ca.Function:
    if setup.closed_form:
        f = stations_function(n_axles, n, setup)
        ins = [ca.MX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
        return ca.Function(f"route_steer_{n}", ins, [f(*ins)[0]])

    solve = newton._StationSolve(setup, n_axles, n)
    inner = [ca.MX.sym(solve.name_in(i), solve.sparsity_in(i)) for i in range(solve.n_in())]
    frozen = ca.Function(f"route_steer_start_{n}", inner, solve(*inner),
                         {"is_diff_in": [False] * len(inner), "is_diff_out": [False, False]})
    ins = [ca.MX.sym(solve.name_in(i), solve.sparsity_in(i)) for i in range(solve.n_in())]
    z, r_solve = frozen(*ins)
    keep = r_solve >= route_newton.RESIDUAL_TOL
    if derivatives == "gradient":
        k = len(PARAM_INPUTS)
        jac = route_newton.jacobian_function(setup)
        jac = jac.map(f"{jac.name()}_{n}", "serial", n, list(range(1, 1 + k)), [])
        inner = [ca.MX.sym(jac.name_in(i), jac.sparsity_in(i)) for i in range(jac.n_in())]
        held = ca.Function(f"route_steer_jacobian_{n}", inner, [jac.call(inner)[0]],
                           {"is_diff_in": [False] * len(inner), "is_diff_out": [False]})
        step = _steer_step(setup)
        step = step.map(f"{step.name()}_{n}", "serial", n, list(range(k)), [])  # the vehicle's inputs shared
        return newton.kept(ca.Function(f"route_steer_{n}", ins, [step(*ins, z, keep, held(z, *ins))]), solve)
    polish = route_newton.polish_function(setup).map(n)
    res = dict(zip(polish.name_out(), polish(*ins, z, keep)))
    return newton.kept(ca.Function(f"route_steer_{n}", ins, [res["steer"]]), solve)


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _steer_step(setup: TyreSetup) -> ca.Function:
    """One station's steer after one Newton step from a start that solves it, through a Jacobian given as an
    input (``models.route.newton_station_function``'s ``frozen_jacobian``): at the start z0(p0) the step's
    derivative in p is -J^-1 dr/dp, the implicit function's."""

    f = newton_station_function(setup, (1.0,), (1,), name="route_station_steer_step", start=True, frozen_jacobian=True)
    out = dict(zip(f.name_out(), f(*f.sx_in())))
    return ca.Function(f.name(), f.sx_in(), [out["steer"]], f.name_in(), ["steer"])


def constraint_rows(st: Stations, variables: tuple[Variable, ...], d: ca.MX, idx: Sequence[int] | np.ndarray,
                    stations: Store | newton.StationFunctions | None = None) -> list:
    """(expr MX, lower, upper, label) of each locked axle's inner road-wheel angle at stations ``idx`` at design d
    (``stations``: the store that keeps the steer functions, ``steer_function``'s)."""
    if not len(idx):
        return []
    vehicle = st.vehicle
    x, C, s, load = design_function(vehicle, variables)(d)
    base = vehicle.params()
    p = VehicleParams(x=x, cornering_stiffness=C, steer=s, load=load, mass=base.mass,
                      yaw_inertia=base.yaw_inertia, reference_load=base.reference_load)
    n = vehicle.n_axles
    ones = ca.DM.ones(n)
    args = param_args(p, ones, ca.DM(st.drive), ones / n, 0.0)
    idx = np.asarray(idx, int)
    zeros = ca.DM.zeros(1, idx.size)  # acceleration and grade act along the path: the steer does not depend on them
    rows = [ca.DM(st.curvature[idx][None, :]), ca.DM(st.speed[idx][None, :]), zeros, ca.DM(st.crossfall[idx][None, :]),
            zeros]

    steer = steer_function(vehicle.tyre_setup(), n, int(idx.size), newton.DERIVATIVES, stations)(*args, *rows)
    # the inner wheels' angles as an SX function of the design and the steering inputs (the Ackermann
    # reference line of models.turning is written for SX), called on the MX ones
    d_sx, steer_sx = ca.SX.sym("d", d.numel()), ca.SX.sym("steer", 1, int(idx.size))
    xs, Cs, ss, loads = design_function(vehicle, variables)(d_sx)
    p_sx = VehicleParams(x=xs, cornering_stiffness=Cs, steer=ss, load=loads, mass=base.mass,
                         yaw_inertia=base.yaw_inertia, reference_load=base.reference_load)
    out = []
    for label, expr, lo, hi in lock_rows(vehicle, p_sx, steer_sx):
        angle = ca.Function("lock_angle", [d_sx, steer_sx], [expr])(d, steer)
        out.append((angle, lo + MARGIN, hi - MARGIN, f"{label} on {st.route}, {st.case}"))
    return out


def circle_note(refused: list[str] | None, vehicle: Vehicle) -> str:
    """The route report's sentence on the circle's optimum and the lock ('' without a lock or a circle's
    optimum): the core problem holds it to the lock on its own circle only; the route stage checks it at
    every curved station of every route and load case (``refused``: the route x load cases whose first
    station needs more steer than a lock, empty where the circle's optimum is drivable; None: not checked)."""
    if refused is None or not has_lock(vehicle):
        return ""
    found = ("needs more than a lock (**Not drivable - circle_optimum** above), so its figures here are those of a "
             "design that cannot drive these routes" if refused else "needs no more than the lock anywhere")
    return (" It is held to the steering lock on its own circle only (the core problem's constraint); "
            f"checked at every curved station of these routes and load cases, it {found}.")
