"""What a route source gives (``Path``) and how it reports bad input (``RouteError``)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class RouteError(ValueError):
    """Bad route input: ``where`` is the key (dotted, below the route entry) or station."""

    def __init__(self, where: str, message: str) -> None:
        super().__init__(f"{where}: {message}" if where else message)
        self.where, self.message = where, message


@dataclass(frozen=True)
class Path:
    """A source's geometry: stations (s, ds, curvature) and what it knows of speed."""

    s: np.ndarray
    ds: np.ndarray
    curvature: np.ndarray
    limit: np.ndarray | None = None  # m/s: speed limit (profile input)
    speed: np.ndarray | None = None  # m/s: driven speed, when the data give it
    x: np.ndarray | None = None  # m, local plane (for the map)
    y: np.ndarray | None = None
    stops: tuple = ()
    info: dict = field(default_factory=dict)
    crossfall: np.ndarray | None = None  # signed fraction, positive falling to the right (None: flat)
    grade: np.ndarray | None = None  # signed fraction, positive uphill (None: level)
