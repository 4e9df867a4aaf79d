"""Twin spacing of one axle on twin tyres [m] (two-track model): the distance between the twin's tyre centres."""
UNIT = "m"
GEOMETRIC = False
NEEDS_AXLE = True
POSITIVE = True
MIN_AXLES = 2
AXLE_PARAMETER = None
COLUMN = "twin_spacing"  # the two-track column of models.vehicle.VehicleParams it sets


def baseline(vehicle, axle):
    return vehicle.axles[vehicle.index(axle)].twin_spacing or 0.0


def apply(cols, value, vehicle, axle):
    cols["twin_spacing"][vehicle.index(axle)] = value
