"""Tread life per axle from friction work per metre: what a user acts on, for the reports' first lines.

life [km] = usable tread of one tyre [kg] / (its friction work per metre [J/m] x k [kg/J] x 1000 m/km),
with k the abrasion coefficient (``optim.core._abrasion``) and its low-high band (a high coefficient gives the
short end of the life band).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from models.route_wear import MG_PER_KJ
from optim.core._abrasion import C1_NOTE
from optim.results import Section

if TYPE_CHECKING:

    from optim.core._abrasion import Abrasion


@dataclass(frozen=True)
class AxleLife(Section):
    """One axle's tyres: friction work per tyre [J/m], usable tread of one tyre [kg], life [km] and its band."""

    axle: str
    tyres: float
    friction_work_per_tyre: float
    tread_mass_kg: float
    tread_life_km: float | None  # None: no friction work, the tread does not wear here
    tread_life_km_range: list  # [at the high coefficient, at the low one]


def life_km(work_per_tyre: float, tread_kg: float, coefficient_mg_per_kJ: float) -> float | None:
    """km until one tyre's usable tread is gone (None without friction work)."""
    rate = work_per_tyre * coefficient_mg_per_kJ * MG_PER_KJ * 1000.0  # kg per km
    return float(tread_kg / rate) if rate > 0 else None


def axle_lives(names: list[str], work_per_metre: np.ndarray, tyres: np.ndarray, tread_kg: np.ndarray, abrasion: Abrasion) -> list[AxleLife]:
    """Per axle: ``work_per_metre`` the axle's friction work per metre driven [J/m]."""
    out = []
    for name, w, n, m in zip(names, np.asarray(work_per_metre, float), tyres, tread_kg):
        per_tyre = float(w / n)
        out.append(AxleLife(name, float(n), per_tyre, float(m), life_km(per_tyre, m, abrasion.coefficient_mg_per_kJ),
                            [life_km(per_tyre, m, abrasion.high_mg_per_kJ), life_km(per_tyre, m, abrasion.low_mg_per_kJ)]))
    return out


def first_worn(lives: list[AxleLife]) -> AxleLife:
    return min(lives, key=lambda a: a.tread_life_km if a.tread_life_km is not None else np.inf)


def _km(v: float | None) -> str:
    return "never" if v is None else f"{v:,.0f} km"


def lead(designs: dict, abrasion: Abrasion, heavy: bool, basis: str) -> str:
    """The report's first lines: first tyres to replace per design, then every axle's life with its band.

    ``designs``: design name -> list of ``AxleLife`` (the first is the one the study recommends).
    """
    parts = []
    for name, lives in designs.items():
        f = first_worn(lives)
        lo, hi = f.tread_life_km_range
        parts.append(f"{name}: **{f.axle}'s tyres after {_km(f.tread_life_km)}** ({_km(lo)} to {_km(hi)})")
    names = list(designs)
    rows = ["| axle | tyres | " + " | ".join(f"tread life, {n} [km]" for n in names) + " |",
            "|---|---|" + "---|" * len(names)]
    for i, a in enumerate(next(iter(designs.values()))):
        cells = []
        for n in names:
            b = designs[n][i]
            cells.append(f"{_km(b.tread_life_km)} ({_km(b.tread_life_km_range[0])}-{_km(b.tread_life_km_range[1])})"
                         .replace(" km", ""))
        rows.append(f"| {a.axle} | {a.tyres:g} | " + " | ".join(cells) + " |")
    text = (f"**First tyres to replace** - {'; '.join(parts)}. Abrasion coefficient {abrasion.coefficient_mg_per_kJ:g} mg/kJ, "
            f"band {abrasion.low_mg_per_kJ:g}-{abrasion.high_mg_per_kJ:g} mg/kJ ({abrasion.source}). {basis}"
            + (f" {C1_NOTE}" if heavy else ""))
    return "## Tread life\n\n" + text + "\n\n" + "\n".join(rows)
