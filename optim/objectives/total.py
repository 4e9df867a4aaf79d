"""``total``: wear summed over the chosen axles and the speeds (speed-weighted)."""
import casadi as ca


def value(axle_wear):
    return ca.sum1(axle_wear)


def nlp(axle_wear):
    return value(axle_wear), ca.SX(0, 1), ca.SX(0, 1)
