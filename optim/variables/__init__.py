"""Design-variable kinds. Each module defines::

    UNIT: str                      # unit of the variable's value
    GEOMETRIC: bool                # moves axles (loads are then re-derived)
    baseline(vehicle, axle) -> float
    apply(cols, value, vehicle, axle) -> None   # edit cols["x"|"cornering_stiffness"|"steer"]

``cols`` holds casadi column vectors, so ``value`` may be a symbol. Adding a
kind means adding a module and an entry in ``KINDS`` (and in the schema's list).
"""
from optim.variables import (
    cg_shift,
    cornering_stiffness,
    cornering_stiffness_scale,
    ld,
    lt,
    steer,
    wheelbase_scale,
)

KINDS = {
    "steer": steer,
    "Ld": ld,
    "Lt": lt,
    "cornering_stiffness": cornering_stiffness,
    "cornering_stiffness_scale": cornering_stiffness_scale,
    "wheelbase_scale": wheelbase_scale,
    "cg_shift": cg_shift,
}
