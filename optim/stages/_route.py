"""Stage ``route``: the adapter the registry loads; the feature is ``optim.routes`` (its stage ``optim.routes._stage``)."""
from __future__ import annotations

from optim.routes._stage import BLOCK, KEY, SECTION, RouteDutyCycle, RouteEntry, applies, check, run

__all__ = ["BLOCK", "KEY", "SECTION", "RouteDutyCycle", "RouteEntry", "applies", "check", "run"]
