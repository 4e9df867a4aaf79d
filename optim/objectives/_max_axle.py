"""``max_axle``: the worst axle's speed-weighted Eq. 11 index (the paper's index, load-weighted).

Solved in epigraph form, so the NLP stays smooth: minimise t subject to
t - W_i >= 0 for every chosen axle i.
"""
from __future__ import annotations

import casadi as ca

BASIS, PER, REDUCE, UNIT = "index", "axle", "max", "N m"
LABEL = "the paper's Eq. 11 index (friction work weighted by axle load) of the worst axle"


def value(axle_wear: ca.SX) -> ca.SX:
    return ca.mmax(axle_wear)


def nlp(axle_wear: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    t = ca.SX.sym("t")
    return t, t, t - axle_wear
