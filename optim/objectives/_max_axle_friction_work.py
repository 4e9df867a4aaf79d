"""``max_axle_friction_work``: the largest axle's friction work [J/m] (epigraph form, as ``max_axle``)."""
from optim.objectives import _max_axle as max_axle

BASIS, PER, REDUCE, UNIT = "friction_work", "axle", "max", "J/m"
LABEL = "friction work of the worst axle [J/m]"
value, nlp = max_axle.value, max_axle.nlp
