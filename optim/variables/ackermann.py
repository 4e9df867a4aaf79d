"""Ackermann fraction of one steered axle [-] (two-track model): 0 parallel wheels, 1 full Ackermann."""
UNIT = "-"
GEOMETRIC = False
NEEDS_AXLE = True
POSITIVE = False
MIN_AXLES = 2
AXLE_PARAMETER = None
COLUMN = "ackermann"  # the two-track column of models.vehicle.VehicleParams it sets


def baseline(vehicle, axle):
    return vehicle.axles[vehicle.index(axle)].ackermann


def apply(cols, value, vehicle, axle):
    cols["ackermann"][vehicle.index(axle)] = value
