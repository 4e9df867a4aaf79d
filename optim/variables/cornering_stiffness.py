"""Cornering stiffness C_i of one axle [N/rad]."""
UNIT = "N/rad"
GEOMETRIC = False


def baseline(vehicle, axle):
    return vehicle.axles[vehicle.index(axle)].cornering_stiffness


def apply(cols, value, vehicle, axle):
    cols["cornering_stiffness"][vehicle.index(axle)] = value
