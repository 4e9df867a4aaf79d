"""The ``wear`` block: the tyres' tread and the abrasion coefficient (their fields are the route block's)."""
from __future__ import annotations

from optim.routes._spec import AbrasionSpec, TyresSpec
from optim.schema import Strict


class WearSpec(Strict):
    """Tread and abrasion data of a study: tread life in km per axle and the tread_life objective's tread masses."""

    tyres: TyresSpec = TyresSpec()
    abrasion: AbrasionSpec = AbrasionSpec()
