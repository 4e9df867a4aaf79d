"""Cited abrasion coefficients (mass of tread lost per friction work), 1 mg/kJ = 1 g/MJ.

- Cenek et al. (1997), as tabulated in RIVM's LEON-T data sheet (``rivm-syso/tyre-friction-abrasion-emission``,
  ``data/TWP emission data_IDIADA_v01_andSIML.xlsx``, sheet "Cenek et al. 1997"): 14 passenger-car tyres,
  1.81-11.18 mg/kJ, median 2.43 (quartiles 2.00 / 3.69).
- RIVM's own fit to the LEON-T abrasion tests at IDIADA (Meesters and Quik; vignette
  ``Estimating_abr_coef_SIML``, "Standard" scenario, read from its violin plot to about +-0.3 mg/kJ):
  motorway 1.8-6.1 (centre about 3.5), rural 3.2-9.1 (about 5.8), urban 2.6-12.2 (about 6.5).

Both measure passenger-car (C1) tyres; no cited value for truck and bus (C3) tyres is known.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from models.vehicle import Vehicle

CENEK = "Cenek et al. (1997), median of 14 passenger-car tyres, range min-max (via RIVM's LEON-T data sheet)"
RIVM = "RIVM's fit to the LEON-T abrasion tests at IDIADA (Meesters and Quik), {driving} driving, centre and range of its runs"

CITED = {  # driving type -> (coefficient, low, high) [mg/kJ], source
    None: ((2.4, 1.8, 11.2), CENEK),
    "motorway": ((3.5, 1.8, 6.1), RIVM.format(driving="motorway")),
    "rural": ((5.8, 3.2, 9.1), RIVM.format(driving="rural")),
    "urban": ((6.5, 2.6, 12.2), RIVM.format(driving="urban")),
}
PUBLISHED_RANGE = (1.8, 12.2)  # mg/kJ: every cited value lies within this
C1_NOTE = ("The published abrasion coefficients are for passenger-car (C1) tyres; no cited value for truck and bus "
           "(C3) tyres is known, so applied to this vehicle they are an assumption.")


@dataclass(frozen=True)
class Abrasion:
    """A resolved coefficient with its low-high band [mg/kJ] and where it comes from."""

    coefficient_mg_per_kJ: float
    low_mg_per_kJ: float
    high_mg_per_kJ: float
    source: str

    def band(self) -> tuple[float, float, float]:
        return self.coefficient_mg_per_kJ, self.low_mg_per_kJ, self.high_mg_per_kJ


def resolve(coefficient: float | None = None, low: float | None = None, high: float | None = None, driving: str | None = None) -> Abrasion:
    """The cited value of ``driving`` (None: Cenek's median), each part replaced where given."""
    (c0, lo0, hi0), source = CITED[driving]
    given = [k for k, v in (("coefficient", coefficient), ("low", low), ("high", high)) if v is not None]
    if given:
        source = f"{', '.join(given)} given by the study; otherwise {source}"
    return Abrasion(c0 if coefficient is None else coefficient, lo0 if low is None else low,
                    hi0 if high is None else high, source)


def range_problem(a: Abrasion) -> str | None:
    """Why a coefficient and its band do not fit together (None: they do)."""
    if not a.low_mg_per_kJ <= a.coefficient_mg_per_kJ <= a.high_mg_per_kJ:
        return (f"abrasion coefficient {a.coefficient_mg_per_kJ:g} mg/kJ lies outside its range "
                f"{a.low_mg_per_kJ:g}-{a.high_mg_per_kJ:g} mg/kJ")
    return None


def is_heavy(vehicle: Vehicle) -> bool:
    """A truck or bus (C3 tyres): mass above 3.5 t, the passenger-car and light-van limit."""
    return vehicle.mass > 3500.0
