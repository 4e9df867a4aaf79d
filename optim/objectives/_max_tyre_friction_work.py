"""``max_tyre_friction_work``: the largest friction work per tyre [J/m]: an axle's over its tyres."""
from optim.objectives import _max_axle as max_axle

BASIS, PER, REDUCE, UNIT = "friction_work", "tyre", "max", "J/m"
LABEL = "friction work per tyre of the worst axle [J/m]"
value, nlp = max_axle.value, max_axle.nlp
