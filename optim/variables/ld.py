"""Ld [m]: distance between the first two axles.

The first axle stays where it is (the front overhang is fixed by the body);
the second axle moves to x_2 = x_1 - Ld. The other axles do not move.
"""
UNIT = "m"
GEOMETRIC = True


def baseline(vehicle, axle=None):
    return vehicle.axles[0].x - vehicle.axles[1].x


def apply(cols, value, vehicle, axle=None):
    cols["x"][1] = cols["x"][0] - value
