"""Objective measures over the chosen axles' speed-weighted sums, one module each (``Measure``).

Two families:

- the paper's Eq. 11 index (``total``, ``max_axle``): each axle's friction work weighted by its
  load, ``W_i = Ab S (-F_i alpha_i) F_N,i / F_N0`` (``BASIS = "index"``);
- physical friction work [J/m] (``BASIS = "friction_work"``): ``-F_i alpha_i`` per axle, not
  weighted by load (``C_i alpha_i^2`` for a linear tyre), per axle, per tyre (``PER = "tyre"``:
  divided by the axle's tyres) or per kg of usable tread of one tyre (``PER = "tread"``: divided
  by the axle's tyres and one tyre's tread mass, ``optim.core._tread``). ``tread_life`` is the largest
  of the last: the first tyres to wear out set it, so minimising it maximises their life.

Each module declares ``BASIS``, ``PER``, ``REDUCE`` (``sum`` or ``max``), ``UNIT`` and ``LABEL``
(how reports name it) and gives ``value`` and ``nlp`` of the chosen axles' sums (``axle_values``).
Adding a measure means adding a module and an entry in ``MEASURES``;
``tests/optim/test_registries.py`` checks that each NLP form has the measure as its optimum.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import casadi as ca
import numpy as np

from optim.objectives import _friction_work as friction_work
from optim.objectives import _max_axle as max_axle
from optim.objectives import _max_axle_friction_work as max_axle_friction_work
from optim.objectives import _max_tyre_friction_work as max_tyre_friction_work
from optim.objectives import _total as total
from optim.objectives import _tread_life as tread_life

if TYPE_CHECKING:

    from optim.study import Objective

__all__ = ["AXLE_OUTPUTS", "MEASURES", "Measure", "PHYSICAL", "axle_output", "axle_scale", "axle_values", "axle_weights",
           "every_axle_value", "label", "reduce", "weighted_values"]


class Measure(Protocol):
    BASIS: str  # index | friction_work
    PER: str  # axle | tyre | tread
    REDUCE: str  # sum | max
    UNIT: str
    LABEL: str

    def value(self, axle_wear: ca.SX) -> ca.SX:
        """The measure itself (casadi; ``axle_wear``: vector of the chosen axles' sums)."""

    def nlp(self, axle_wear: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """Smooth NLP form (f, t, g): minimise f over the extra variables t subject to g >= 0."""


MEASURES: dict[str, Measure] = {"total": total, "max_axle": max_axle, "friction_work": friction_work,
                                "max_axle_friction_work": max_axle_friction_work,
                                "max_tyre_friction_work": max_tyre_friction_work, "tread_life": tread_life}
PHYSICAL = tuple(k for k, m in MEASURES.items() if m.BASIS == "friction_work")


def axle_scale(measure: str, objective: Objective) -> np.ndarray:
    """Per-axle factor on an axle's friction work under ``measure`` (all axles): 1, 1/tyres or
    1/(tyres x tread mass of one tyre [kg])."""
    per = MEASURES[measure].PER
    n = len(objective.tyres)
    if per == "axle":
        return np.ones(n)
    if per == "tyre":
        return 1.0 / np.asarray(objective.tyres, float)
    return 1.0 / (np.asarray(objective.tyres, float) * np.asarray(objective.tread_mass, float))


def axle_values(measure: str, wear: ca.DM | ca.SX, friction_work: ca.DM | ca.SX, objective: Objective) -> ca.DM | ca.SX:
    """The chosen axles' speed-weighted sums that ``measure`` reduces (casadi).

    ``wear``: the Eq. 11 index, ``friction_work``: -F alpha [J/m], both n_axles x n_speeds.
    """
    w = ca.DM(list(objective.speed_weights))
    if MEASURES[measure].BASIS == "index":
        sums = ca.mtimes(wear, w)
    else:
        sums = ca.mtimes(friction_work, w) * ca.DM(axle_scale(measure, objective))
    return sums[list(objective.axles)]


def axle_weights(measure: str, objective: Objective) -> np.ndarray:
    """``measure``'s chosen axles' sums as weights (a, b), stacked: a * index sums + b * friction-work sums
    (``weighted_values``). Each measure's sums are one of the two, so the other's weights are 0: the
    measures of one NLP form (``Measure.nlp``) are one parametric NLP with these weights as parameters
    (``optim.problem.parametric_nlp``), and each measure's sums come out as the same numbers."""
    chosen = list(objective.axles)
    ones, zeros = np.ones(len(chosen)), np.zeros(len(chosen))
    if MEASURES[measure].BASIS == "index":
        return np.concatenate([ones, zeros])
    return np.concatenate([zeros, axle_scale(measure, objective)[chosen]])


def weighted_values(weights: ca.SX, wear: ca.SX, friction_work: ca.SX, objective: Objective) -> ca.SX:
    """The chosen axles' sums a * (Eq. 11 index) + b * (friction work), ``weights`` = (a, b) stacked
    (``axle_weights``); with a measure's weights, exactly ``axle_values`` of that measure (x * 1 + y * 0 = x)."""
    w = ca.DM(list(objective.speed_weights))
    chosen, n = list(objective.axles), len(objective.axles)
    return weights[:n] * ca.mtimes(wear, w)[chosen] + weights[n:] * ca.mtimes(friction_work, w)[chosen]


AXLE_OUTPUTS = {"axle": "friction_work", "tyre": "friction_work_per_tyre", "tread": "friction_work_per_tread_kg"}


def axle_output(measure: str) -> str:
    """Name of the per-axle quantity ``measure`` reduces: ``wear`` (the Eq. 11 index), ``friction_work``,
    ``friction_work_per_tyre`` or ``friction_work_per_tread_kg`` (the sensitivity's outputs, the compare page)."""
    m = MEASURES[measure]
    return "wear" if m.BASIS == "index" else AXLE_OUTPUTS[m.PER]


def every_axle_value(measure: str, axle_wear: list[float] | ca.SX, axle_friction_work: list[float] | ca.SX, objective: Objective) -> list[float] | np.ndarray | ca.SX:
    """Every axle's speed-weighted sum under ``measure`` (casadi or numbers): its Eq. 11 index, or its friction
    work times the measure's per-axle factor (``axle_scale``)."""
    if MEASURES[measure].BASIS == "index":
        return axle_wear
    scale = axle_scale(measure, objective)
    if isinstance(axle_friction_work, (ca.SX, ca.MX, ca.DM)):
        return axle_friction_work * ca.DM(scale)
    return np.asarray(axle_friction_work, float) * scale


def reduce(measure: str, values: np.ndarray) -> float:
    """The measure of numeric per-axle values (the chosen axles' sums)."""
    values = np.asarray(values, float)
    return float(values.sum() if MEASURES[measure].REDUCE == "sum" else values.max())


def label(measure: str) -> str:
    return MEASURES[measure].LABEL
