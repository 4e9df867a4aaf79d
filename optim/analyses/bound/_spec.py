"""The ``bound:`` block of a study file (pydantic, strict; ``optim.schema``'s field types) and its checks."""
from __future__ import annotations

from typing import TYPE_CHECKING

from optim.schema import AxleName, Real, Strict, short_list

if TYPE_CHECKING:
    from models.vehicle import Vehicle
    from optim.schema import CoreSpec


class BoundSpec(Strict):
    """Convex lower bound (fixed_path only): axles that may steer independently (default: the steered ones)."""

    steerable: short_list(AxleName, 1, key="axles") | None = None
    timeout_s: Real("timeout") = 3600.0  # the convex solver's time limit (reached: no bound, the stage says so)


def validate(spec: CoreSpec, vehicle: Vehicle | None) -> list:
    """Semantic checks of the ``bound`` block: [(dotted location, message)]."""
    block = getattr(spec, "bound", None)
    if block is None:
        return []
    errors: list[tuple[tuple[str, ...], str]] = []
    if spec.maneuver.kind not in ("fixed_path", "route"):
        errors.append((("bound",), f"the convex bound needs maneuver.kind fixed_path (got {spec.maneuver.kind}): "
                                   "under step_steer the designs do not drive the same path"))
    if vehicle is None or block.steerable is None:
        return errors
    names = vehicle.axle_names
    for a in block.steerable:
        if a not in names:
            errors.append((("bound", "steerable"), f"no axle '{a}' (axles: {', '.join(names)})"))
    if len(set(block.steerable)) != len(block.steerable):
        errors.append((("bound", "steerable"), "an axle is named more than once"))
    needed = [a.name for a in vehicle.axles if a.steer != 0]
    if spec.design is not None:
        needed += [v.axle for v in spec.design.variables if v.name == "steer" and v.axle]
    missing = [a for a in dict.fromkeys(needed) if a not in block.steerable]
    if missing:
        errors.append((("bound", "steerable"), f"must include every steered axle, or it is no lower bound (missing: {', '.join(missing)})"))
    return errors
