"""The tread-life stage's report text: what the lives rest on (the table is ``optim.core._life.lead``'s)."""
from __future__ import annotations

from typing import TYPE_CHECKING

from optim.core import _life as life

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

    from optim.core._life import AxleLife


def basis(kind: str, axle_names: Sequence[str], tread_kg: Iterable[float], density: float, measure: str,
          designs: dict[str, list[AxleLife]]) -> str:
    """The lives' basis; with three designs (the study's optimum, the tread-life optimum, the baseline) first
    how much longer the tread-life optimum keeps the first tyres."""
    text = (f"Basis: lateral friction work -F alpha per tyre on the study's `{kind}` maneuver, the speeds "
            "sharing the distance as the speed weights do; as if the vehicle drove only this maneuver (no straights, no "
            "longitudinal slip). Tread: " + ", ".join(f"{a} {m:.3g} kg" for a, m in zip(axle_names, tread_kg))
            + f" usable per tyre ({density:g} kg/m^3).")
    names = list(designs)
    if len(names) == 3:
        a, b = (life.first_worn(designs[n]).tread_life_km for n in names[:2])
        if a and b and b > a * (1 + 1e-6):
            text = (f"The tread-life optimum keeps the first tyres {100 * (b / a - 1):.1f} % longer than the study's optimum "
                    f"under `{measure}`. " + text)
    return text
