"""Per-axle tread geometry and mass from a tyre block (``optim.routes._spec.TyresSpec``) and the vehicle.

Usable tread mass of one tyre [kg] = rho x pi D w h (``models.route_wear.tread_mass``): a tread band of
diameter D and width w (the study's values, else the axle's tyre file's [DIMENSION] WIDTH and
2 x UNLOADED_RADIUS, else ``FALLBACK_SIZE``), usable depth h (new minus legal minimum) and rubber density rho.
The route stage and the ``tread_life`` objective read the same numbers.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from models.route_wear import tread_mass

if TYPE_CHECKING:
    from models.tyres import TyreModel
    from models.vehicle import Vehicle
    from optim.routes._spec import TyresSpec

FALLBACK_SIZE = {"tread_width": 0.26, "diameter": 1.076}  # m, 315/80R22.5 estimates for an axle without a tyre file


def _per_axle(value: float | Sequence[float], n: int, errors: list[str]) -> list[float]:
    values = list(value) if isinstance(value, Sequence) else [value] * n
    if len(values) != n:
        errors.append(f"{len(values)} values for {n} axles")
        return [values[0]] * n
    return values


def tyre_file_size(tyre: TyreModel | None) -> dict[str, float | str | None] | None:
    """{file, tread_width, diameter} of an axle's .tir file (a linearised tyre keeps its file), None without one."""
    mf = getattr(tyre, "saturating", None) or tyre
    dims, file = getattr(mf, "dimensions", None), getattr(mf, "file", None)
    if dims is None or file is None:
        return None
    return {"file": file, "tread_width": dims.width,
            "diameter": None if dims.unloaded_radius is None else 2.0 * dims.unloaded_radius}


def geometry(t: TyresSpec, vehicle: Vehicle) -> dict[str, Any]:
    """Per-axle tread geometry of tyre block ``t``: the study's values, else the axle's tyre file, else FALLBACK_SIZE
    (arrays per axle [m, or tyres for ``count``], their sources ``*_from`` as lists of str, and ``density``)."""
    errors: list[str] = []
    n = vehicle.n_axles
    count = t.count if t.count is not None else [a.tyres for a in vehicle.axles]
    out: dict[str, Any] = {"tread_depth": np.asarray(_per_axle(t.tread_depth, n, errors), float)}
    files = [tyre_file_size(a.tyre) for a in vehicle.axles]
    for key in ("tread_width", "diameter"):
        given = getattr(t, key)
        if given is not None:
            out[key] = np.asarray(_per_axle(given, n, errors), float)
            out[key + "_from"] = ["study"] * n
        else:
            out[key] = np.array([f[key] if f and f[key] is not None else FALLBACK_SIZE[key] for f in files])
            out[key + "_from"] = [f["file"] if f and f[key] is not None else "estimate" for f in files]
    out["count"] = np.asarray(_per_axle(count, n, errors), float)
    out["density"] = t.density
    return out


def mass_per_tyre(t: TyresSpec, vehicle: Vehicle) -> np.ndarray:
    """Usable tread mass of one tyre of each axle [kg]."""
    g = geometry(t, vehicle)
    return tread_mass(1.0, g["tread_depth"], g["tread_width"], g["diameter"], g["density"])
