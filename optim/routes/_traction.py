"""Where a route's traction and braking act: the ``longitudinal`` block's splits for a load case's vehicle."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from models.axles import default_drive_split

if TYPE_CHECKING:
    from models.vehicle import Vehicle
    from optim.routes._spec import LongitudinalSpec


def splits(lon: LongitudinalSpec, vehicle: Vehicle) -> tuple[np.ndarray, np.ndarray]:
    """(drive, brake) shares per axle from the ``route.longitudinal`` block (``optim.routes._spec.LongitudinalSpec``):
    its splits, else the unsteered axles for traction (every axle if all steer) and the static loads for
    braking. A load case's lifted axle (load 0) drives and brakes nothing: the others share its part."""
    loads = np.array([a.load for a in vehicle.axles])
    drive = np.asarray(lon.drive_split, float) if lon.drive_split is not None else np.array(default_drive_split(vehicle), float)
    brake = np.asarray(lon.brake_split, float) if lon.brake_split is not None else loads / loads.sum()
    down = loads > 0
    drive, brake = (np.where(down, v, 0.0) / np.where(down, v, 0.0).sum() for v in (drive, brake))
    return drive, brake
