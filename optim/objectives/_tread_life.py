"""``tread_life``: maximise the life of the first tyres to wear out.

Minimises the largest friction work per kg of usable tread of one tyre [J/(m kg)]: an axle's
friction work over its tyres and one tyre's tread mass (``optim.core._tread``). With one abrasion
coefficient k for all axles, tread life [m] = 1 / (k x this), so the axle with the largest value
is the first to need new tyres (epigraph form, as ``max_axle``).
"""
from optim.objectives import _max_axle as max_axle

BASIS, PER, REDUCE, UNIT = "friction_work", "tread", "max", "J/(m kg)"
LABEL = "friction work per kg of usable tread of one tyre, worst axle [J/(m kg)]: the first tyres to wear out"
value, nlp = max_axle.value, max_axle.nlp
