"""Vehicle description for the linear single-track model with any number of axles.

Conventions (SI throughout): axle position ``x`` [m] is signed, positive ahead of
the centre of gravity; ``cornering_stiffness`` [N/rad] is the whole axle's;
``load`` [N] is the axle's static normal load; ``steer`` is the steer gain
``s_i`` so that the axle's steer angle is ``delta_i = s_i * delta`` (0 = not
steered, negative = counter-steered).

``Vehicle`` is numeric and immutable; ``VehicleParams`` holds the same numbers
as casadi column vectors (SX, MX or DM), so that everything computed from it
can be differentiated with respect to design parameters.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from models._constants import GRAVITY
from models._types import Expr, Scalar
from models.axles import setup_of, tyre_of
from models.roll import roll_setup_of

if TYPE_CHECKING:
    from models.axles import TyreSetup
    from models.roll import RollSetup
    from models.tyres import TyreModel

ROLL_KEYS = ("roll_stiffness", "roll_centre_height", "unsprung_mass", "unsprung_cg_height", "effective_track")


@dataclass(frozen=True)
class Axle:
    """One axle. ``cornering_stiffness`` [N/rad] is always the axle's small-slip
    stiffness at its static load, whatever the tyre model (for a Magic Formula
    tyre: tyres * C_tyre(load / tyres)). ``tyre`` None is the linear tyre.
    ``tyres`` 2 (single) or 4 (twin); ``track_width`` [m] (needed only with
    load transfer); ``mu`` the friction coefficient of a linear tyre's check;
    ``roll_stiffness_share`` None = the axle's share of the static load (the rigid body's split).

    The static roll model (``models.roll``): ``roll_stiffness`` K [N m/rad], ``roll_centre_height``
    [m], ``unsprung_mass`` [kg] (default 0), ``unsprung_cg_height`` [m] (default the tyre file's
    UNLOADED_RADIUS, the wheel centre), ``effective_track`` [m] the lever of the axle's load
    transfer (twin tyres: between the two twin pairs' centres; default ``track_width``)."""

    name: str
    x: float
    cornering_stiffness: float
    load: float
    steer: float = 0.0
    tyres: int = 2
    track_width: float | None = None
    tyre: TyreModel | None = None
    mu: float | None = None
    roll_stiffness_share: float | None = None
    max_steer_deg: float | None = None  # steering lock of the inner road wheel [deg]; None = no lock
    ackermann: float = 0.0  # 0 parallel wheels, 1 full Ackermann (blended linearly in angle)
    twin_spacing: float | None = None  # m between the centres of the two tyres of a twin (tyres == 4)
    roll_stiffness: float | None = None
    roll_centre_height: float | None = None
    unsprung_mass: float | None = None
    unsprung_cg_height: float | None = None
    effective_track: float | None = None


@dataclass(frozen=True)
class Body:
    """Body outline for the swept path: length, width [m], front overhang ahead of the first axle [m]."""

    length: float
    width: float
    front_overhang: float


@dataclass(frozen=True)
class Vehicle:
    """Numeric vehicle: mass [kg], yaw_inertia [kg m^2], axles front to rear.

    ``reference_load`` F_N0 [N] of the wear index (Eq. 11); None means the mean
    static axle load.
    """

    mass: float
    yaw_inertia: float
    axles: tuple[Axle, ...]
    reference_load: float | None = None
    name: str = field(default="vehicle", compare=False)
    cg_height: float = 0.0  # m; 0 = no lateral load transfer; the whole vehicle's CG (sprung and unsprung)
    kinematics: str = "small_angle"  # "exact" | "small_angle" (models.kinematics)
    model: str = "single_track"  # "single_track" | "two_track"
    ackermann_reference_x: float | None = None  # m; None = the mean x of the unsteered axles
    body: Body | None = None
    # "rigid": the rigid body's load transfer; "roll": the static roll model (models.roll); None: roll
    # when every axle gives a roll_stiffness, else rigid
    load_transfer: str | None = None
    lifted: tuple[str, ...] = ()  # axles lifted off the road (not in ``axles``; ``lift_axles``)

    @property
    def n_axles(self) -> int:
        return len(self.axles)

    @property
    def axle_names(self) -> list[str]:
        return [a.name for a in self.axles]

    @property
    def resolved_reference_load(self) -> float:
        if self.reference_load is not None:
            return float(self.reference_load)
        return float(np.mean([a.load for a in self.axles]))

    def index(self, axle_name: str) -> int:
        return self.axle_names.index(axle_name)

    def with_axles(self, **columns: Sequence[float]) -> Vehicle:
        """Copy with per-axle columns replaced, e.g. ``with_axles(steer=[1, 0.8, 0, 0])``."""
        axles = []
        for i, axle in enumerate(self.axles):
            values: dict[str, Any] = {k: float(v[i]) for k, v in columns.items()}
            axles.append(replace(axle, **values))
        return replace(self, axles=tuple(axles))

    def tyre_setup(self) -> TyreSetup:
        """The vehicle's tyres and load transfer as a hashable ``models.axles.TyreSetup``."""

        return setup_of(self)

    def roll_setup(self) -> RollSetup | None:
        """The static roll model's ``models.roll.RollSetup``, or None for the rigid body (see ``load_transfer``)."""

        return roll_setup_of(self)

    def params(self) -> VehicleParams:
        def col(key: str) -> ca.DM:
            return ca.DM([getattr(a, key) for a in self.axles])
        return VehicleParams(
            x=col("x"),
            cornering_stiffness=col("cornering_stiffness"),
            steer=col("steer"),
            load=col("load"),
            mass=ca.DM(self.mass),
            yaw_inertia=ca.DM(self.yaw_inertia),
            reference_load=ca.DM(self.resolved_reference_load),
        )

    def to_dict(self) -> dict[str, Any]:

        return {
            "name": self.name,
            "mass": self.mass,
            "yaw_inertia": self.yaw_inertia,
            "reference_load": self.resolved_reference_load,
            "cg_height": self.cg_height,
            "kinematics": self.kinematics,
            "model": self.model,
            **({"load_transfer": "roll"} if self.roll_setup() is not None else {}),
            **({"lifted": list(self.lifted)} if self.lifted else {}),
            "axles": [
                {
                    "name": a.name,
                    "x": a.x,
                    "cornering_stiffness": a.cornering_stiffness,
                    "load": a.load,
                    "steer": a.steer,
                    "tyres": a.tyres,
                    "track_width": a.track_width,
                    "roll_stiffness_share": a.roll_stiffness_share,
                    **({k: getattr(a, k) for k in ROLL_KEYS} if self.roll_setup() is not None else {}),
                    "tyre": tyre_of(a).describe(),
                    "max_steer_deg": a.max_steer_deg,
                }
                for a in self.axles
            ],
            "body": None if self.body is None else {"length": self.body.length, "width": self.body.width,
                                                    "front_overhang": self.body.front_overhang},
        }


@dataclass(frozen=True)
class VehicleParams:
    """The vehicle as casadi column vectors (length n_axles) and scalars."""

    x: Expr
    cornering_stiffness: Expr
    steer: Expr
    load: Expr
    mass: Scalar
    yaw_inertia: Scalar
    reference_load: Scalar
    # two-track design columns (None: the setup's constants, models.kinematics)
    ackermann: Expr | None = None
    twin_spacing: Expr | None = None
    # the static roll model's design column (None: the roll setup's constants, models.roll)
    roll_stiffness: Expr | None = None


def two_axle_loads(mass: float, x_front: float, x_rear: float) -> tuple[float, float]:
    """Static axle loads [N] of a two-axle vehicle from vertical and pitch equilibrium."""
    wheelbase = x_front - x_rear
    weight = mass * GRAVITY
    return weight * (-x_rear) / wheelbase, weight * x_front / wheelbase


def equilibrium_residual(mass: float, x: ArrayLike, load: ArrayLike) -> tuple[float, float]:
    """Relative residuals of vertical (sum F = M g) and pitch (sum x F = 0) equilibrium.

    Pitch residual is relative to M g times the axle spread.
    """
    x = np.asarray(x, float)
    load = np.asarray(load, float)
    weight = mass * GRAVITY
    spread = float(np.ptp(x)) or 1.0
    return (load.sum() - weight) / weight, float(x @ load) / (weight * spread)


def load_centre(x: ArrayLike, load: ArrayLike) -> float:
    """Longitudinal position [m] of the resultant of the axle loads."""
    x = np.asarray(x, float)
    load = np.asarray(load, float)
    return float(x @ load / load.sum())


def lift_axles(vehicle: Vehicle, names: Iterable[str]) -> Vehicle:
    """The vehicle on the axles that touch the road, ``names`` lifted: a lifted axle carries no load and
    no force and wears nothing, so it leaves the model; the others' loads follow from vertical and pitch
    equilibrium by ``redistribute_loads`` of their own loads (exactly statics when two axles remain).
    The caller checks that the statics hold (two axles or more, the CG between the first and the last,
    every load positive)."""
    names = set(names)
    keep = [a for a in vehicle.axles if a.name not in names]
    loads = redistribute_loads(vehicle.mass, ca.DM([a.x for a in keep]), ca.DM([a.load for a in keep]))
    axles = tuple(replace(a, load=float(f)) for a, f in zip(keep, np.array(loads).ravel()))
    lifted = tuple(a.name for a in vehicle.axles if a.name in names)
    return replace(vehicle, axles=axles, lifted=vehicle.lifted + lifted)


def redistribute_loads(mass: Scalar, x: Expr, load_ref: Expr) -> Expr:
    """Axle loads at new axle positions ``x`` (the load-sharing rule of design changes).

    The loads are the ones nearest to the reference loads ``load_ref`` in
    relative terms (minimise sum((F_i - F_ref,i)/F_ref,i)^2) that satisfy
    vertical (sum F_i = M g) and pitch (sum x_i F_i = 0) equilibrium about the
    CG. For two axles this is exactly statics; for more it keeps each axle's
    share as close to the study's as equilibrium allows, and reproduces
    ``load_ref`` unchanged when the axles have not moved. Works on casadi
    symbols, so loads follow geometry design variables with exact derivatives.
    """
    n = x.shape[0]
    E = ca.vertcat(ca.DM.ones(1, n), x.T)  # 2 x n
    rhs = ca.vertcat(mass * GRAVITY, 0)
    W = ca.diag(load_ref**2)
    correction = ca.mtimes([W, E.T, ca.solve(ca.mtimes([E, W, E.T]), rhs - ca.mtimes(E, load_ref))])
    return load_ref + correction
