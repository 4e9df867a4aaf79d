"""``max_axle``: the worst axle's speed-weighted wear (it sets the tyre replacement interval).

Solved in epigraph form, so the NLP stays smooth: minimise t subject to
t - W_i >= 0 for every chosen axle i.
"""
import casadi as ca


def value(axle_wear):
    return ca.mmax(axle_wear)


def nlp(axle_wear):
    t = ca.SX.sym("t")
    return t, t, t - axle_wear
