"""``total``: the paper's Eq. 11 index summed over the chosen axles and the speeds (speed-weighted)."""
from __future__ import annotations

import casadi as ca

BASIS, PER, REDUCE, UNIT = "index", "axle", "sum", "N m"
LABEL = "the paper's Eq. 11 index (friction work weighted by axle load), summed over the axles"


def value(axle_wear: ca.SX) -> ca.SX:
    return ca.sum1(axle_wear)


def nlp(axle_wear: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    return value(axle_wear), ca.SX(0, 1), ca.SX(0, 1)
