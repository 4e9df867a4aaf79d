"""The typed section of the tread-life stage: results.json ``wear``."""
from __future__ import annotations

from dataclasses import dataclass

from optim.core._life import AxleLife
from optim.results import Section


@dataclass(frozen=True)
class AbrasionCoefficient(Section):
    """The abrasion coefficient the lives rest on [mg/kJ], its band and its source (``optim.core._abrasion``)."""

    coefficient: float
    low: float
    high: float
    source: str


@dataclass(frozen=True)
class FirstWorn(Section):
    """A design's first tyres to replace: their axle and after how many km (None: they do not wear)."""

    axle: str
    km: float | None
    km_range: list  # [at the high coefficient, at the low one]


@dataclass(frozen=True)
class WearLife(Section):
    """results.json ``wear``: per design, each axle's tread life; the coefficient and its source.

    ``designs`` and ``first_worn`` are maps from a design's name (as the report names it) to its values."""

    basis: str
    abrasion_mg_per_kJ: AbrasionCoefficient
    designs: dict[str, list[AxleLife]]  # design name -> each axle's life, front to rear
    first_worn: dict[str, FirstWorn]  # design name -> its first tyres to replace
