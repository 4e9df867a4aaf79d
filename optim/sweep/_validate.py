"""Semantic checks of the ``sweep`` block against the rest of the study: ``(dotted path, message)`` pairs."""
from __future__ import annotations

from typing import TYPE_CHECKING

from optim.sweep._sampling import grid_levels

if TYPE_CHECKING:
    from optim.schema import CoreSpec
    from optim.sweep._spec import SweepSpec

MAX_DESIGNS = 50_000_000  # stored rows: a guard against typos (samples are held in memory)
MAX_REDUCED_DESIGNS = 1_000_000_000  # store: reduced draws designs chunk by chunk: memory does not grow with them


def sweep_errors(spec: CoreSpec | None) -> list[tuple[tuple[str, ...], str]]:
    """The errors of the study's ``sweep`` block; none without one (or without a validated input, ``spec`` None)."""
    sw: SweepSpec | None = getattr(spec, "sweep", None)  # the block the registry adds to the core's schema
    if spec is None or sw is None:
        return []
    errors: list[tuple[tuple[str, ...], str]] = []
    if spec.design is None:
        errors.append((("sweep",), "a sweep needs a design block (its variables and bounds)"))
        return errors
    n = len(spec.design.variables)
    if sw.radii is not None and spec.maneuver.kind != "fixed_path":
        errors.append((("sweep", "radii"), f"radii need maneuver kind fixed_path (got {spec.maneuver.kind})"))
    if isinstance(sw.levels, list) and len(sw.levels) != n:
        errors.append((("sweep", "levels"), f"{len(sw.levels)} levels for {n} design variables"))
    if sw.method == "grid":

        levels = grid_levels(n, sw.points, sw.levels) if not (isinstance(sw.levels, list) and len(sw.levels) != n) else []
        size = 1
        for k in levels:
            size *= k
    else:
        size = sw.points or 0
    reduced = sw.store == "reduced"
    limit = MAX_REDUCED_DESIGNS if reduced else MAX_DESIGNS
    if size > limit:
        errors.append((("sweep",), f"{size} designs exceed the limit of {limit}"
                       + ("" if reduced else " (store: reduced keeps no rows and allows more)")))
    if reduced and sw.method == "lhs":
        errors.append((("sweep", "method"), "store: reduced draws the designs chunk by chunk: use method grid or "
                                             "sobol (a Latin hypercube is drawn whole)"))
    if reduced and (sw.precision != "float64" or sw.compression != "snappy" or sw.design_table):
        errors.append((("sweep", "store"), "precision, compression and design_table are for stored rows, not store: reduced"))
    return errors
