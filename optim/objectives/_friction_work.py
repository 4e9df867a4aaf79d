"""``friction_work``: the chosen axles' friction work summed [J/m], not weighted by load.

For linear tyres the sum of C_i alpha_i^2 at each speed, weighted by the speed weights.
"""
from optim.objectives import _total as total

BASIS, PER, REDUCE, UNIT = "friction_work", "axle", "sum", "J/m"
LABEL = "friction work summed over the axles [J/m]"
value, nlp = total.value, total.nlp
