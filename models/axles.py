"""Axles on their tyres: lateral load transfer and the axle's lateral force.

Load transfer (steady state, rigid body). At lateral
acceleration a_y, axle i carries::

    dFz_i = share_i * M * a_y * h / T_i
    outer side F_N,i/2 + dFz_i,   inner side F_N,i/2 - dFz_i

(h the CG height, T_i the track width, share_i the roll-stiffness share, by
default F_N,i / sum F_N). Each side's load is spread evenly over its
tyres/2 tyres; both sides run at the axle's slip angle alpha_i, so::

    F_i = tyres/2 * (Fy(alpha_i, Fz_out) + Fy(alpha_i, Fz_in)),  Fz_side = load_side / (tyres/2)

Here a_y > 0 turns left and "outer" is the right-hand side; everything is
written with the signed a_y, so it is smooth and symmetric in the turn's
direction. An inner side at load 0 or less is a wheel lift: no steady state
(``lift_margin`` <= 0).

With the static roll model (``setup.roll``, ``models.roll``) dFz_i follows from the axles' roll
stiffnesses, roll centres and unsprung masses instead, and the axles' inner wheels lift one after
another: a lifted side carries 0 (its tyres no force) and the steady state holds until the last
inner wheel lifts (``lift_margin`` is then the roll model's rollover margin: 1 at rest, 0 at the
static rollover threshold). The rigid body above is the roll model's limit of infinite roll
stiffness with the roll centres on the ground, no unsprung mass and K_i in the ratio of share_i.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import cache, wraps
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any, TypeVar, cast

import casadi as ca

from models import roll as roll_model
from models._types import Expr, Scalar
from models.tyres import Linear, MagicFormula, TyreModel

if TYPE_CHECKING:
    from models.roll import RollSetup
    from models.vehicle import Axle, Vehicle, VehicleParams

Out = TypeVar("Out")  # what an axle body gives: an expression or a tuple of them

LIFTED_LOAD = 1.0  # N: the load a lifted tyre is evaluated at (the Magic Formula's B = K/(C D) is 0/0 at 0)


@dataclass(frozen=True)
class TyreSetup:
    """What the casadi graphs hold constant: per-axle tyre models and counts, load transfer."""

    tyres: tuple[TyreModel, ...]  # per axle
    n_tyres: tuple[int, ...]
    track_width: tuple[float, ...]
    reference_stiffness: tuple[float, ...]  # the axle's C at the study's loads: stiffness_scale = C / this
    roll_share: tuple[float, ...] | None  # None = static-load share
    cg_height: float
    kinematics: str = "small_angle"  # "small_angle" | "exact" (models.kinematics)
    drive_split: tuple[float, ...] | None = None  # share of the traction per axle; None = the unsteered axles
    model: str = "single_track"  # "single_track" | "two_track" (models.kinematics)
    ackermann: tuple[float, ...] | None = None  # per axle, 0 parallel .. 1 full Ackermann (two_track)
    twin_spacing: tuple[float, ...] | None = None  # per axle [m], 0 = no twin split (two_track)
    ackermann_reference_x: float = 0.0  # x [m] of the Ackermann reference line (two_track)
    steered: tuple[bool, ...] | None = None  # per axle: steered in the study, so its wheels take Ackermann angles
    roll: RollSetup | None = None  # the static roll model (models.roll); None = the rigid body

    @property
    def all_linear(self) -> bool:
        return all(isinstance(t, Linear) for t in self.tyres)

    @property
    def exact(self) -> bool:
        """The exact kinematics (the two-track model has no small-angle form)."""
        return self.kinematics == "exact" or self.model == "two_track"

    @property
    def two_track(self) -> bool:
        return self.model == "two_track"

    @property
    def closed_form(self) -> bool:
        """Linear tyres on the small-angle single-track model: the steady state in closed form (else Newton)."""
        return self.all_linear and not self.exact

    @property
    def has_friction(self) -> bool:
        return all(t.friction_coefficient() is not None for t in self.tyres)


def linearised(tyre: MagicFormula, load: float, n_tyres: int, friction: bool = True) -> Linear:
    """The linear tyre of a Magic Formula one at the static axle load: C at F_N/n, mu = |PDY1| LMUY
    (``friction`` False: no mu, no friction check; every preset keeps it on)."""
    mu = tyre.friction_coefficient() if friction else None
    return Linear(float(tyre.cornering_stiffness(load / n_tyres)), mu, saturating=tyre)


def with_static_stiffness(vehicle: Vehicle) -> Vehicle:
    """Each axle's ``cornering_stiffness`` = tyres * C_tyre(load / tyres) of its tyre (linear ones kept)."""
    axles = []
    for a in vehicle.axles:
        if isinstance(a.tyre, MagicFormula):
            a = replace(a, cornering_stiffness=a.tyres * float(a.tyre.cornering_stiffness(a.load / a.tyres)))
        elif isinstance(a.tyre, Linear) and a.tyre.saturating is not None:
            lin = linearised(a.tyre.saturating, a.load, a.tyres, a.tyre.mu is not None)
            a = replace(a, tyre=lin, cornering_stiffness=a.tyres * lin.stiffness)
        axles.append(a)
    return replace(vehicle, axles=tuple(axles))


def with_designed_stiffness(base: Vehicle, designed: Vehicle) -> Vehicle:
    """``designed`` (``base`` with its axle columns moved by a design) with each axle's tyre scaled by
    C_designed / C_base, so the vehicle carries a designed stiffness in its tyres as the problem does
    (``stiffness_scale`` = C / reference): a Magic Formula axle's Ky (LKY) and then its
    ``cornering_stiffness`` the static one at the designed load; a linear tyre's stiffness."""
    axles = []
    for b, a in zip(base.axles, designed.axles):
        if a.tyre is not None:
            tyre = a.tyre.scaled(a.cornering_stiffness / b.cornering_stiffness)
            a = replace(a, tyre=tyre)
            if isinstance(tyre, MagicFormula):
                a = replace(a, cornering_stiffness=a.tyres * float(tyre.cornering_stiffness(a.load / a.tyres)))
        axles.append(a)
    return replace(designed, axles=tuple(axles))


def on_tyre_model(vehicle: Vehicle, model: str) -> Vehicle:
    """The vehicle with every axle on ``model``: "linear" linearises each Magic Formula tyre at its
    static load (mu = PDY1); "magic_formula" puts each linearised tyre back on its file's formula.
    Raises ValueError naming an axle that has no tyre file for "magic_formula"."""
    axles = []
    for a in vehicle.axles:
        if model == "linear" and isinstance(a.tyre, MagicFormula):
            lin = linearised(a.tyre, a.load, a.tyres)
            a = replace(a, tyre=lin, cornering_stiffness=a.tyres * lin.stiffness, mu=None)
        elif model == "magic_formula" and not isinstance(a.tyre, MagicFormula):
            if not (isinstance(a.tyre, Linear) and a.tyre.saturating is not None):
                raise ValueError(f"axle '{a.name}' has no tyre file for the magic_formula model")
            a = replace(a, tyre=a.tyre.saturating)
        axles.append(a)
    return with_static_stiffness(replace(vehicle, axles=tuple(axles)))


def tyre_of(axle: Axle) -> TyreModel:
    """The axle's tyre model (a linear tyre when none is given; the axle's own mu wins for a linear one)."""
    if isinstance(axle.tyre, Linear) and axle.mu is not None:
        return Linear(axle.tyre.stiffness, axle.mu, saturating=axle.tyre.saturating)
    if axle.tyre is not None:
        return axle.tyre
    return Linear(axle.cornering_stiffness / axle.tyres, axle.mu)


def setup_of(vehicle: Vehicle) -> TyreSetup:
    shares = [a.roll_stiffness_share for a in vehicle.axles]
    return TyreSetup(
        tyres=tuple(tyre_of(a) for a in vehicle.axles),
        n_tyres=tuple(int(a.tyres) for a in vehicle.axles),
        track_width=tuple(float(a.track_width or 1.0) for a in vehicle.axles),  # unused when cg_height = 0
        # a load case's lifted axle has C = 0: its tyres scale by 0 / 1 (no force), not by 0 / 0
        reference_stiffness=tuple(float(a.cornering_stiffness) or 1.0 for a in vehicle.axles),
        # every axle's share or none (the study checks)
        roll_share=None if all(s is None for s in shares) else tuple(float(cast(float, s)) for s in shares),
        cg_height=float(vehicle.cg_height),
        kinematics=vehicle.kinematics,
        drive_split=default_drive_split(vehicle) if vehicle.kinematics == "exact" else None,
        **(_two_track_fields(vehicle) if vehicle.model == "two_track" else {}),
        roll=vehicle.roll_setup(),
    )


def reference_x(vehicle: Vehicle) -> float:
    """x [m] of the Ackermann reference line: the vehicle's own, else the mean x of its unsteered axles."""
    if vehicle.ackermann_reference_x is not None:
        return float(vehicle.ackermann_reference_x)
    xs = [a.x for a in vehicle.axles if a.steer == 0]
    return float(sum(xs) / len(xs)) if xs else float(min(a.x for a in vehicle.axles))


def _two_track_fields(vehicle: Vehicle) -> dict[str, Any]:
    x_ref = reference_x(vehicle)
    return {"model": "two_track", "ackermann": tuple(float(a.ackermann) for a in vehicle.axles),
            "twin_spacing": tuple(float(a.twin_spacing or 0.0) for a in vehicle.axles),
            "ackermann_reference_x": x_ref,
            # an axle on the reference line has no Ackermann angle (its arm is 0): it steers parallel
            "steered": tuple(a.steer != 0 and abs(a.x - x_ref) > 1e-6 for a in vehicle.axles)}


def default_drive_split(vehicle: Vehicle) -> tuple[float, ...]:
    """The traction's share per axle: the unsteered axles equally (every axle if all are steered)."""
    driven = [float(a.steer == 0) for a in vehicle.axles]
    if not any(driven):
        driven = [1.0] * len(driven)
    return tuple(d / sum(driven) for d in driven)


def side_loads(p: VehicleParams, setup: TyreSetup, a_y: Scalar) -> tuple[Expr, Expr]:
    """(outer, inner) side loads [N] per axle (n_axles column vectors) at lateral acceleration a_y."""
    load = p.load
    if setup.roll is not None:
        transfer = roll_model.state_called(load, p.mass, a_y, setup.roll, getattr(p, "roll_stiffness", None))[0]
        return load / 2 + transfer, load / 2 - transfer
    share = ca.DM(setup.roll_share) if setup.roll_share is not None else load / ca.sum1(load)
    transfer = share * p.mass * a_y * setup.cg_height / ca.DM(setup.track_width)
    return load / 2 + transfer, load / 2 - transfer


def lift_margin(p: VehicleParams, setup: TyreSetup, a_y: Scalar) -> Expr:
    """min_i inner_i / (F_N,i / 2): 1 without load transfer, 0 at the first wheel lift (the roll model:
    its rollover margin, 0 when the last inner wheel lifts)."""
    if setup.roll is not None:
        return roll_model.state_called(p.load, p.mass, a_y, setup.roll, getattr(p, "roll_stiffness", None))[2]
    outer, inner = side_loads(p, setup, a_y)
    r = ca.fmin(outer, inner) / (p.load / 2)
    return ca.mmin(r) if r.shape[0] > 1 else r


def _per_setup(body: Callable[[VehicleParams, TyreSetup, Expr, Scalar], Out]) -> Callable[[VehicleParams, TyreSetup, Expr, Scalar], Out]:
    """``body(p, setup, alpha, a_y)`` as one casadi Function per setup, called on the arguments.

    Written out op by op from Python, a Magic Formula axle costs about 0.6 ms per tyre call to
    build (each operation crosses into casadi); calling its Function inlines the same expression
    graph at C++ speed, so every graph built on the axles (Newton steps, steady-state outputs, the
    NLP) costs a fraction. The values are those of ``body``: the same operations in the same order.
    ``body`` reads only ``p.load``, ``p.mass``, ``p.cornering_stiffness`` and, with the roll model,
    ``p.roll_stiffness`` (an input then: a design column; the setup's where ``p`` has none).
    """
    @cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
    def function(setup: TyreSetup) -> tuple[ca.Function, bool]:
        n = len(setup.tyres)
        alpha, a_y = ca.SX.sym("alpha", n), ca.SX.sym("a_y")
        load, mass, stiffness = ca.SX.sym("load", n), ca.SX.sym("mass"), ca.SX.sym("C", n)
        roll = [ca.SX.sym("roll_stiffness", n)] if setup.roll is not None else []
        # the inputs ``body`` reads, under VehicleParams' names
        inputs = SimpleNamespace(load=load, mass=mass, cornering_stiffness=stiffness, roll_stiffness=roll[0] if roll else None)
        out: Expr | tuple[Expr, ...] = body(cast("VehicleParams", inputs), setup, alpha, a_y)
        many = isinstance(out, tuple)
        return ca.Function(body.__name__.strip("_"), [alpha, a_y, load, mass, stiffness] + roll, list(out) if many else [out]), many

    @wraps(body)
    def call(p: VehicleParams, setup: TyreSetup, alpha: Expr, a_y: Scalar) -> Out:
        f, many = function(setup)
        roll = [] if setup.roll is None else [roll_model.stiffness_of(setup.roll, getattr(p, "roll_stiffness", None))]
        out = f(alpha, a_y, p.load, p.mass, p.cornering_stiffness, *roll)
        return cast(Out, tuple(out) if many else out)
    call.body = body  # type: ignore[attr-defined]  # the Python definition (tests compare the two)
    return call


def _per_axle(p: VehicleParams, setup: TyreSetup, alpha: Expr, a_y: Scalar,
              fn: Callable[[TyreModel, Expr, Expr, Expr, Expr, float], Expr]) -> list[Expr]:
    outer, inner = side_loads(p, setup, a_y)
    rows = []
    for i, tyre in enumerate(setup.tyres):
        half = setup.n_tyres[i] / 2
        scale = p.cornering_stiffness[i] / setup.reference_stiffness[i]
        fo, fi = outer[i] / half, inner[i] / half
        if setup.roll is not None:  # a lifted side carries 0: its tyres are evaluated at 1 N (no force), not at 0/0
            fo, fi = ca.fmax(fo, LIFTED_LOAD), ca.fmax(fi, LIFTED_LOAD)
        rows.append(fn(tyre, alpha[i], fo, fi, scale, half))
    return rows


@_per_setup
def axle_forces(p: VehicleParams, setup: TyreSetup, alpha: Expr, a_y: Scalar) -> Expr:
    """F_i [N] per axle (column vector)."""
    def force(tyre: TyreModel, a: Expr, fo: Expr, fi: Expr, scale: Expr, half: float) -> Expr:
        return half * (tyre.lateral_force(a, fo, scale) + tyre.lateral_force(a, fi, scale))
    return ca.vertcat(*_per_axle(p, setup, alpha, a_y, force))


@_per_setup
def axle_series_forces(p: VehicleParams, setup: TyreSetup, alpha: Expr, a_y: Scalar) -> Expr:
    """F_i [N] per axle from each tyre's ``lateral_force_series`` (a polynomial in alpha: the start of
    the fast steady state, ``models.nonlinear.solve_fast``)."""
    def force(tyre: TyreModel, a: Expr, fo: Expr, fi: Expr, scale: Expr, half: float) -> Expr:
        return half * (tyre.lateral_force_series(a, fo, scale) + tyre.lateral_force_series(a, fi, scale))
    return ca.vertcat(*_per_axle(p, setup, alpha, a_y, force))


@_per_setup
def side_forces(p: VehicleParams, setup: TyreSetup, alpha: Expr, a_y: Scalar) -> tuple[Expr, Expr]:
    """(outer, inner) lateral force of one tyre [N] per axle."""
    rows = _per_axle(p, setup, alpha, a_y,
                     lambda t, a, fo, fi, s, h: ca.horzcat(t.lateral_force(a, fo, s), t.lateral_force(a, fi, s)))
    m: Expr = ca.vertcat(*rows)
    return m[:, 0], m[:, 1]


@_per_setup
def tyre_utilisation(p: VehicleParams, setup: TyreSetup, alpha: Expr, a_y: Scalar) -> tuple[Expr, Expr]:
    """(outer, inner) |Fy| / peak of one tyre per axle; 0 where the tyre has no friction limit.

    A linear tyre does not move force to its loaded side, so its per-side
    figure would be an artefact of the model: it is judged on the axle, its
    force against mu times the axle's static load (both sides the same).
    """
    def util(tyre: TyreModel, a: Expr, fo: Expr, fi: Expr, scale: Expr, half: float) -> Expr:
        if tyre.friction_coefficient() is None:
            return ca.horzcat(0 * a, 0 * a)
        if isinstance(tyre, Linear):
            mean = (fo + fi) / 2
            u = ca.fabs(tyre.lateral_force(a, mean, scale)) / tyre.peak_force(mean)
            return ca.horzcat(u, u)
        return ca.horzcat(ca.fabs(tyre.lateral_force(a, fo, scale)) / tyre.peak_force(fo),
                          ca.fabs(tyre.lateral_force(a, fi, scale)) / tyre.peak_force(fi))
    m: Expr = ca.vertcat(*_per_axle(p, setup, alpha, a_y, util))
    return m[:, 0], m[:, 1]


def small_slip_stiffness(p: VehicleParams, setup: TyreSetup) -> Expr:
    """Each axle's small-slip stiffness at its static load, no transfer [N/rad] (the linear start)."""
    return _small_slip_stiffness(p, setup, ca.DM.zeros(len(setup.tyres)), 0.0)


def loaded_small_slip_stiffness(p: VehicleParams, setup: TyreSetup, a_y: Scalar) -> Expr:
    """Each axle's small-slip stiffness at its outer and inner loads at lateral acceleration a_y [N/rad]."""
    return _small_slip_stiffness(p, setup, ca.DM.zeros(len(setup.tyres)), a_y)


@_per_setup
def _small_slip_stiffness(p: VehicleParams, setup: TyreSetup, alpha: Expr, a_y: Scalar) -> Expr:
    rows = _per_axle(p, setup, alpha, a_y,
                     lambda t, a, fo, fi, s, h: h * (t.cornering_stiffness(fo, s) + t.cornering_stiffness(fi, s)))
    return ca.vertcat(*rows)
