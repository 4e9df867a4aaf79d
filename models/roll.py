"""Static roll: each axle's lateral load transfer from its roll stiffness, and the static rollover threshold.

The model (steady state, small roll angles; the multi-axle form of the textbook formula of
Gillespie, *Fundamentals of Vehicle Dynamics*, SAE 1992, ch. 8 "Suspension roll", and Milliken &
Milliken, *Race Car Vehicle Dynamics*, SAE 1995, ch. 18; the staged lift-off of heavy vehicles as in
Winkler's static roll model, UMTRI, e.g. Winkler & Ervin, *Rollover of heavy commercial vehicles*,
UMTRI-99-19, 2000):

- The sprung mass rolls as one rigid body by the angle phi about the roll axis, which passes
  through each axle's roll centre (height ``h_r,i``). Axle i carries the sprung mass
  ``m_s,i = F_N,i / g - m_u,i``; its unsprung mass ``m_u,i`` has its CG at ``h_u,i`` (the wheel
  centre) and does not roll. ``cg_height`` h is the CG height of the whole vehicle (sprung and
  unsprung), so ``M h = m_s h_s + sum m_u,i h_u,i`` gives the sprung mass's CG height h_s.
- Each axle's suspension resists the roll by ``K_i phi`` (roll stiffness K_i [N m/rad]); the
  sprung mass's lateral force reaches axle i through its roll centre (``m_s,i a_y h_r,i``), its
  unsprung mass adds ``m_u,i a_y h_u,i``. So, before any wheel lifts::

      dFz_i T_i = K_i phi + a_y c_i,          c_i = m_s,i h_r,i + m_u,i h_u,i
      phi       = a_y (M h - sum c_i) / (sum K_i - w),   w = m_s g h' = g (M h - sum c_i)

  with ``h' = h_s - h_ra`` the sprung CG's height above the roll axis (``m_s h_ra = sum m_s,i
  h_r,i``: for two axles exactly the straight roll axis at the sprung CG) and ``w phi`` the moment
  of the sprung weight shifted sideways by the roll. dFz_i is the load moved from the inner to the
  outer side of axle i; T_i its effective track (twin tyres: between the centres of the two twin
  pairs). Summed over the axles: ``sum dFz_i T_i = M a_y h + w phi`` (the whole vehicle's moment).
- An axle whose inner wheels have lifted carries its whole load on the outer side: its moment
  stays at ``F_N,i T_i / 2`` and its roll stiffness no longer adds. So the roll equilibrium is::

      sum_i min(F_N,i T_i / 2, K_i phi + a_y c_i) = M a_y h + w phi

  whose smallest root phi (the stable branch from phi = 0) is found exactly: the left-hand side is
  the minimum over the lifted sets S of lines l_S(phi), so the root is the largest root of the
  lines with a positive slope ``sum_{i not in S} K_i - w``. The axles lift one after another;
  the static rollover threshold (SRT) is the a_y at which the last inner wheel lifts, or earlier
  where the axles still on the ground cannot hold the body (slope <= 0: the roll diverges).
- Rigid tyres (no vertical tyre compliance), no suspension lash, no lateral offset of the outer
  wheels' contact under load: the SRT is an upper estimate of a tilt-table result (tyre compliance
  lowers it by a few percent), exact in the limit of a rigid body (``sum F_N,i T_i / (2 M h)``).

Everything with casadi, so the load transfer and the roll angle have exact derivatives with respect
to the axle loads and the mass (design variables move them).
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from functools import cache
from itertools import combinations
from typing import TYPE_CHECKING, cast

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from models._constants import GRAVITY
from models._types import Expr, Scalar

if TYPE_CHECKING:
    from models.vehicle import Axle, Vehicle

# rad (8.6 deg): the roll moment m_s h' (a_y cos phi + g sin phi) is taken as m_s h' (a_y + g phi), within 1.2 %
# there (cos phi); at the presets' 10 deg SRT the exact trigonometry gives a 1 % higher SRT (tests/models/test_roll_range.py)
ROLL_ANGLE_RANGE = 0.15


@dataclass(frozen=True)
class RollSetup:
    """The roll model's constants per axle (front to rear) and the vehicle's CG height; hashable."""

    roll_stiffness: tuple[float, ...]  # K_i [N m/rad], suspension and anti-roll bar together
    roll_centre_height: tuple[float, ...]  # h_r,i [m] above the ground
    unsprung_mass: tuple[float, ...]  # m_u,i [kg]
    unsprung_cg_height: tuple[float, ...]  # h_u,i [m], the wheel centre
    track: tuple[float, ...]  # effective track T_i [m] (twin tyres: between the twin pairs' centres)
    cg_height: float  # h [m], the whole vehicle's CG height (sprung and unsprung)


@dataclass(frozen=True)
class Rollover:
    """The static rollover threshold and how the vehicle gets there (SI; ``srt_g`` in units of g)."""

    lateral_acceleration: float  # the SRT [m/s^2]
    roll_angle: float  # phi at the SRT [rad]
    lift_order: tuple[int, ...]  # axle indices in the order their inner wheels lift
    lift_acceleration: tuple[float, ...]  # a_y [m/s^2] of each lift, in that order
    reason: str  # "last_wheel_lift" or "roll_instability" (the axles left on the ground cannot hold the body)

    @property
    def srt_g(self) -> float:
        return self.lateral_acceleration / GRAVITY


def _terms(load: Expr, mass: Scalar, roll: RollSetup, stiffness: Expr | None = None) -> tuple[Expr, Expr, Expr, Expr, Scalar, Expr]:
    """(cap, c, K, T, Mh, w): each axle's moment capacity F_N T / 2 and roll-centre/unsprung lever c,
    roll stiffness and track, the whole vehicle's M h and the sprung weight's roll moment w per rad.
    ``stiffness``: K per axle (a casadi column: a design variable), default the setup's."""
    K, T = stiffness_of(roll, stiffness), ca.DM(roll.track)
    m_u = ca.DM(roll.unsprung_mass)
    c = (load / GRAVITY - m_u) * ca.DM(roll.roll_centre_height) + m_u * ca.DM(roll.unsprung_cg_height)
    Mh = mass * roll.cg_height
    return load * T / 2, c, K, T, Mh, GRAVITY * (Mh - ca.sum1(c))


def stiffness_of(roll: RollSetup, stiffness: Expr | None = None) -> Expr:
    """K per axle: ``stiffness`` (numbers or casadi symbols) where given, else the setup's constants."""
    return ca.DM(roll.roll_stiffness) if stiffness is None else stiffness


def _subsets(n: int) -> list[tuple[int, ...]]:
    return [s for k in range(n + 1) for s in combinations(range(n), k)]


def state(load: Expr, mass: Scalar, a_y: Scalar, roll: RollSetup, stiffness: Expr | None = None) -> tuple[Expr, Expr, Expr]:
    """(transfer, phi, margin) at lateral acceleration a_y (casadi, signed: a_y > 0 turns left);
    ``stiffness`` the axles' K (a design column) in place of the setup's.

    ``transfer`` [N, n x 1]: the load each axle moves from its inner to its outer side; ``phi``
    [rad] the sprung mass's roll angle (the sign of a_y); ``margin``: 1 at rest, 0 at rollover
    (the smallest moment left on any lifted set's line, relative to that set's capacity), < 0
    beyond it, where ``transfer`` and ``phi`` are no equilibrium.
    """
    n = len(roll.roll_stiffness)
    cap, c, K, T, Mh, w = _terms(load, mass, roll, stiffness)
    sign = ca.if_else(a_y >= 0, 1, -1)
    a = sign * a_y
    roots, lines = [], []
    for S in _subsets(n):
        free = [i for i in range(n) if i not in S]
        slope = sum((K[i] for i in free), ca.DM(0)) - w
        held = sum((cap[i] for i in S), ca.DM(0))
        intercept = held + a * sum((c[i] for i in free), ca.DM(0)) - Mh * a
        positive = slope > 0
        safe = ca.if_else(positive, slope, 1)
        roots.append(ca.if_else(positive, -intercept / safe, -1.0))
        lines.append((S, slope, intercept, held))
    phi = ca.mmax(ca.vertcat(*roots))
    margin = ca.DM(1.0)
    for S, slope, intercept, held in lines:
        if S:  # a set of lifted axles only (no load, nothing held) has no line of its own
            margin = ca.fmin(margin, ca.if_else(ca.logic_and(slope <= 0, held > 0), (intercept + slope * phi) / held, 1.0))
    transfer = ca.fmin(cap, K * phi + a * c) / T
    return sign * transfer, sign * phi, margin


def load_transfer(load: Expr, mass: Scalar, a_y: Scalar, roll: RollSetup, stiffness: Expr | None = None) -> Expr:
    """Each axle's load transfer [N] (inner -> outer) at a_y: ``state``'s first output."""
    return state(load, mass, a_y, roll, stiffness)[0]


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _state_of_stiffness(roll: RollSetup) -> ca.Function:
    n = len(roll.roll_stiffness)
    load, mass, a_y, stiffness = ca.SX.sym("load", n), ca.SX.sym("mass"), ca.SX.sym("a_y"), ca.SX.sym("K", n)
    return ca.Function("roll_state_k", [load, mass, a_y, stiffness], list(state(load, mass, a_y, roll, stiffness)))


def state_called(load: Expr, mass: Scalar, a_y: Scalar, roll: RollSetup, stiffness: Expr | None = None) -> tuple[Expr, ...]:
    """``state`` as one call of a casadi Function built once per roll setup: the same operations in the
    same order (the same numbers), without crossing into casadi op by op at every call (7 ms a call with
    numbers, and as much per graph that inlines it)."""
    return tuple(_state_of_stiffness(roll)(load, mass, a_y, stiffness_of(roll, stiffness)))


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def state_function(roll: RollSetup) -> ca.Function:
    """``(load, mass, a_y) -> (transfer, phi, margin)`` as a casadi Function (numbers or symbols)."""
    n = len(roll.roll_stiffness)
    load, mass, a_y = ca.SX.sym("load", n), ca.SX.sym("mass"), ca.SX.sym("a_y")
    return ca.Function("roll_state", [load, mass, a_y], list(state(load, mass, a_y, roll)),
                       ["load", "mass", "a_y"], ["transfer", "roll_angle", "margin"])


def sprung_cg_height(loads: ArrayLike, mass: float, roll: RollSetup) -> float:
    """h_s [m]: the sprung mass's CG height from the whole vehicle's (``M h = m_s h_s + sum m_u h_u``)."""
    m_u, h_u = np.array(roll.unsprung_mass), np.array(roll.unsprung_cg_height)
    m_s = np.sum(np.asarray(loads, float)) / GRAVITY - m_u.sum()
    return float((mass * roll.cg_height - m_u @ h_u) / m_s)


def rollover(loads: ArrayLike, mass: float, roll: RollSetup) -> Rollover:
    """The static rollover threshold by the staged lift-off (each stage linear in a_y, solved in turn).

    Stage with the lifted set L: ``phi = (a (M h - sum_{free} c) - sum_L F_N T / 2) / (sum_{free} K - w)``;
    the next free axle to lift is the one whose ``K_i phi + a c_i`` first reaches ``F_N,i T_i / 2``.
    """
    F_N = np.asarray(loads, float)
    cap, c, K, _, Mh_, w_ = (np.array(ca.DM(v), float).ravel() for v in _terms(ca.DM(F_N), mass, roll))
    Mh, w = float(Mh_[0]), float(w_[0])
    n = len(F_N)
    lifted = [i for i in range(n) if not F_N[i] > 0]  # a lifted axle holds nothing
    order: list[int] = []
    accel: list[float] = []
    a, phi = 0.0, 0.0
    while len(lifted) < n:
        free = [i for i in range(n) if i not in lifted]
        D = K[free].sum() - w
        if D <= 0:
            return Rollover(a, phi, tuple(order), tuple(accel), "roll_instability")
        A, B = Mh - c[free].sum(), cap[lifted].sum()
        lift = {i: (cap[i] + K[i] * B / D) / (K[i] * A / D + c[i]) for i in free}
        i = min(lift, key=lambda j: lift[j])
        a = max(a, lift[i])
        phi = (a * A - B) / D
        lifted.append(i)
        order.append(i)
        accel.append(a)
    return Rollover(a, phi, tuple(order), tuple(accel), "last_wheel_lift")


def unsprung_height(axle: Axle) -> float | None:
    """h_u [m] of an axle: its ``unsprung_cg_height``, else its tyre file's UNLOADED_RADIUS (the wheel centre)."""
    if axle.unsprung_cg_height is not None:
        return float(axle.unsprung_cg_height)
    tyre = getattr(axle.tyre, "saturating", None) or axle.tyre
    dims = getattr(tyre, "dimensions", None)
    return None if dims is None or dims.unloaded_radius is None else float(dims.unloaded_radius)


def uses_roll_model(vehicle: Vehicle) -> bool:
    """The roll model applies: ``load_transfer`` "roll", or unset with every axle's roll_stiffness given;
    and a CG height above the ground (0 is the paper's model without load transfer)."""
    if vehicle.cg_height <= 0 or vehicle.load_transfer == "rigid":
        return False
    given = [a.roll_stiffness is not None for a in vehicle.axles]
    return vehicle.load_transfer == "roll" or all(given)


def roll_setup_of(vehicle: Vehicle) -> RollSetup | None:
    """The vehicle's ``RollSetup`` (None: the rigid body). Assumes a validated vehicle (``problems``)."""
    if not uses_roll_model(vehicle):
        return None
    # a load case's lifted axle (load 0) has no wheels on the road: it holds no roll moment and its
    # unsprung mass rides with the body (no stiffness, no unsprung mass of its own; it transfers nothing)
    down = [a.load > 0 for a in vehicle.axles]
    # the keys the roll model needs are given (``problems``)
    return RollSetup(
        roll_stiffness=tuple(float(cast(float, a.roll_stiffness)) if d else 0.0 for a, d in zip(vehicle.axles, down)),
        roll_centre_height=tuple(float(cast(float, a.roll_centre_height)) for a in vehicle.axles),
        unsprung_mass=tuple(float(a.unsprung_mass or 0.0) if d else 0.0 for a, d in zip(vehicle.axles, down)),
        unsprung_cg_height=tuple(float(unsprung_height(a) or 0.0) for a in vehicle.axles),
        track=tuple(float(cast(float, a.effective_track or a.track_width)) for a in vehicle.axles),
        cg_height=float(vehicle.cg_height),
    )


def problems(vehicle: Vehicle) -> list[tuple[int | None, str, str]]:
    """What keeps the roll model from applying to ``vehicle``: [(axle index or None, key, message)]."""
    if not uses_roll_model(vehicle):
        return []
    out: list[tuple[int | None, str, str]] = []
    for i, a in enumerate(vehicle.axles):
        for key in ("roll_stiffness", "roll_centre_height"):
            if getattr(a, key) is None:
                out.append((i, key, f"axle '{a.name}' needs {key} for the roll model (load_transfer: roll)"))
        if a.roll_stiffness is not None and not a.roll_stiffness > 0:
            out.append((i, "roll_stiffness", f"axle '{a.name}': roll_stiffness must be > 0 N m/rad (got {a.roll_stiffness:g}); "
                                               "a rigid body is load_transfer: rigid"))
        if a.roll_stiffness_share is not None:
            out.append((i, "roll_stiffness_share", f"axle '{a.name}': roll_stiffness_share is the rigid body's split; "
                                                   "with the roll model the split follows from roll_stiffness (remove it, or set load_transfer: rigid)"))
        if a.track_width is None and a.effective_track is None:
            out.append((i, "track_width", f"axle '{a.name}' needs a track_width for the roll model"))
        m_u = a.unsprung_mass or 0.0
        if m_u < 0 or m_u * GRAVITY >= a.load:
            out.append((i, "unsprung_mass", f"axle '{a.name}': unsprung_mass {m_u:g} kg must be >= 0 and below the axle's load "
                                            f"({a.load / GRAVITY:.6g} kg)"))
        if m_u > 0 and unsprung_height(a) is None:
            out.append((i, "unsprung_cg_height", f"axle '{a.name}' needs unsprung_cg_height (its tyre gives no UNLOADED_RADIUS)"))
    if out:
        return out
    roll = roll_setup_of(vehicle)
    assert roll is not None  # uses_roll_model
    loads = [a.load for a in vehicle.axles]
    h_s = sprung_cg_height(loads, vehicle.mass, roll)
    for i, a in enumerate(vehicle.axles):
        if not cast(float, a.roll_centre_height) < h_s:  # given (checked above)
            out.append((i, "roll_centre_height", f"axle '{a.name}': roll centre {a.roll_centre_height:g} m is not below the sprung "
                                                 f"mass's CG ({h_s:.4g} m from cg_height {vehicle.cg_height:g} m)"))
    if out:
        return out
    cap, c, K, _, Mh, w = (np.array(ca.DM(v), float).ravel() for v in _terms(ca.DM(loads), vehicle.mass, roll))
    if not K.sum() > w[0]:
        out.append((None, "roll_stiffness", f"the axles' roll stiffness {K.sum():.4g} N m/rad cannot hold the sprung mass "
                                            f"upright (needs more than m_s g h' = {w[0]:.4g} N m/rad)"))
    return out


def upright_stiffness(loads: Iterable[float], mass: float, roll: RollSetup) -> float:
    """m_s g h' [N m/rad]: the total roll stiffness the axles need, and must exceed, to hold the body upright."""
    return float(_terms(ca.DM(list(loads)), mass, roll)[5])


def srt_expression(load: Expr, mass: Scalar, roll: RollSetup, stiffness: Expr | None = None) -> Expr:
    """The SRT [m/s^2] as a casadi expression of the axle loads and the mass: the staged lift-off of
    ``rollover`` with every lift order written out (each stage's next axle is the one that lifts first,
    chosen by ``if_else``), so it follows the loads wherever their order changes; exact derivatives
    away from ties (where the branches meet with equal values). ``stiffness``: K (a design column)."""
    cap, c, K, _, Mh, w = _terms(load, mass, roll, stiffness)
    n = len(roll.roll_stiffness)
    # a stage's equilibrium and the stages after it depend on the set of axles lifted, not on the order they
    # lifted in (only the fallback ``a``, the last lift, does): built once per set, 2^n stages instead of one
    # per order (n! of them; 1950 stage graphs for four axles, and a graph that many times larger)
    staged: dict[frozenset[int], tuple[Expr, Expr]] = {}

    def stage(lifted: list[int]) -> tuple[Expr, Expr]:
        free = [j for j in range(n) if j not in lifted]
        D = sum((K[j] for j in free), ca.DM(0)) - w
        stable = D > 0
        D_safe = ca.if_else(stable, D, 1)
        A = Mh - sum((c[j] for j in free), ca.DM(0))
        B = sum((cap[j] for j in lifted), ca.DM(0))
        lift = {i: (cap[i] + K[i] * B / D_safe) / (K[i] * A / D_safe + c[i]) for i in free}
        value = after(lifted + [free[-1]], lift[free[-1]])
        for i in reversed(free[:-1]):
            first = ca.DM(1)
            for j in free:
                if j != i:
                    first = ca.logic_and(first, lift[i] <= lift[j])
            value = ca.if_else(first, after(lifted + [i], lift[i]), value)
        return stable, value

    def after(lifted: list[int], a: Expr) -> Expr:
        if len(lifted) == n:
            return a
        key = frozenset(lifted)
        if key not in staged:
            staged[key] = stage(lifted)
        stable, value = staged[key]
        return ca.if_else(stable, value, a)

    return after([], ca.DM(0))
