"""Objective measures over the chosen axles' speed-weighted wear sums.

Each module defines::

    value(axle_wear) -> SX          # the measure itself (axle_wear: vector of per-axle sums)
    nlp(axle_wear)   -> (f, t, g)   # smooth NLP form: objective, extra variables, g >= 0

Adding a measure means adding a module and an entry in ``MEASURES``.
"""
from optim.objectives import max_axle, total

MEASURES = {"total": total, "max_axle": max_axle}
