"""Design-variable kinds: one module each, registered in ``KINDS``; each describes its own rules.

A kind (``DesignVariable``) declares its unit, whether it moves axles (loads
are then re-derived), whether it belongs to one axle, whether its value must
stay positive, the fewest axles it makes sense on and, when the variable *is*
one axle's parameter, which column of ``models.vehicle.VehicleParams`` that is.
A kind with ``NUMERIC_VEHICLE`` sets a field of the numeric vehicle outside the axle columns
(``apply_vehicle``) besides its design column. ``check`` enforces these rules for a study's variables and the variants'
modifications alike. Adding a kind means adding a module and an entry in
``KINDS``; the schema takes its names from here.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import casadi as ca

from optim.variables import _ackermann as ackermann
from optim.variables import _cg_shift as cg_shift
from optim.variables import _cornering_stiffness as cornering_stiffness
from optim.variables import _cornering_stiffness_scale as cornering_stiffness_scale
from optim.variables import _ld as ld
from optim.variables import _lt as lt
from optim.variables import _roll_stiffness as roll_stiffness
from optim.variables import _roll_stiffness_front_share as roll_stiffness_front_share
from optim.variables import _steer as steer
from optim.variables import _tandem_shift as tandem_shift
from optim.variables import _twin_spacing as twin_spacing
from optim.variables import _wheelbase_scale as wheelbase_scale
from optim.variables._axle import axle_index

if TYPE_CHECKING:
    from models.vehicle import Vehicle

__all__ = ["KINDS", "TWO_TRACK_KINDS", "DesignVariable", "check"]


class DesignVariable(Protocol):
    UNIT: str  # unit of the variable's value
    GEOMETRIC: bool  # moves axles: the static loads are re-derived
    NEEDS_AXLE: bool  # takes an ``axle`` (and only then)
    POSITIVE: bool  # its value must stay > 0 (a length or a stiffness)
    MIN_AXLES: int  # fewest axles of a vehicle it applies to
    AXLE_PARAMETER: str | None  # the VehicleParams column of its axle it replaces, or None

    def baseline(self, vehicle: Vehicle, axle: str | None) -> float:
        """The variable's value on ``vehicle`` as given."""

    def apply(self, cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None) -> None:
        """Edit ``cols["x" | "cornering_stiffness" | "steer"]`` (casadi columns; ``value`` may be a symbol)."""


KINDS: dict[str, DesignVariable] = {
    "steer": steer,
    "Ld": ld,
    "Lt": lt,
    "tandem_shift": tandem_shift,
    "cornering_stiffness": cornering_stiffness,
    "cornering_stiffness_scale": cornering_stiffness_scale,
    "wheelbase_scale": wheelbase_scale,
    "cg_shift": cg_shift,
    "ackermann": ackermann,
    "twin_spacing": twin_spacing,
    "roll_stiffness": roll_stiffness,
    "roll_stiffness_front_share": roll_stiffness_front_share,
}
TWO_TRACK_KINDS = tuple(k for k, m in KINDS.items() if getattr(m, "COLUMN", None))  # set a two-track column


def check(name: str, axle: str | None, vehicle: Vehicle, lower: float | None = None, scale: float | None = None) -> list:
    """Problems of one use of kind ``name``: [(field, message)], field ``axle``, ``name``, ``bounds`` or ``scale``.

    ``lower``: the smallest value the use allows (a lower bound, or a set value);
    ``scale``: a modification given as a scale of the variable's original value.
    """
    kind = KINDS[name]
    errors = []
    if kind.NEEDS_AXLE and axle is None:
        return [("axle", f"'{name}' needs an axle")]
    if not kind.NEEDS_AXLE and axle is not None:
        return [("axle", f"'{name}' takes no axle")]
    if vehicle is not None and axle is not None and axle not in vehicle.axle_names:
        return [("axle", f"no axle '{axle}' (axles: {', '.join(vehicle.axle_names)})")]
    if vehicle is not None and vehicle.n_axles < kind.MIN_AXLES:
        errors.append(("name", f"'{name}' needs {kind.MIN_AXLES} or more axles (the vehicle has {vehicle.n_axles})"))
        return errors
    if name in TWO_TRACK_KINDS and vehicle is not None:
        a = vehicle.axles[axle_index(vehicle, axle)]
        if vehicle.model != "two_track":
            return [("name", f"'{name}' acts on the two-track model only (vehicle.model: two_track)")]
        if name == "ackermann" and a.steer == 0:
            return [("axle", f"axle '{axle}' is not steered: it has no Ackermann angle")]
        if name == "twin_spacing" and not a.twin_spacing:
            return [("axle", f"axle '{axle}' has no twin_spacing to vary (a twin axle, tyres: 4, with twin_spacing)")]
    if getattr(kind, "NEEDS_ROLL", False) and vehicle is not None and vehicle.roll_setup() is None:
        errors.append(("name", f"'{name}' needs the static roll model (every axle's roll_stiffness, vehicle.load_transfer: roll)"))
        return errors
    if kind.POSITIVE and lower is not None and lower <= 0:
        errors.append(("bounds", f"'{name}' must stay positive: {lower:g} <= 0"))
    if scale is not None and vehicle is not None and kind.baseline(vehicle, axle) == 0:
        errors.append(("scale", f"'{name}' is 0 originally: give a value [{kind.UNIT}], not a scale"))
    return errors
