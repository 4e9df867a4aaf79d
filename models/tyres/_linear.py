"""Linear tyre (the paper's model): Fy = -c * alpha per tyre.

c [N/rad] is the tyre's cornering stiffness (the axle's divided by its number
of tyres); the axle's force is then -C alpha whatever the load transfer.
``mu`` (optional) is the friction coefficient of the friction check: the peak
force of a tyre at load Fz is mu * Fz.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

from models._types import Expr, Scalar

if TYPE_CHECKING:
    from models.tyres._magic_formula import MagicFormula

NAME = "linear"


class Linear:
    name = NAME

    def __init__(self, stiffness: float, mu: float | None = None, saturating: MagicFormula | None = None) -> None:
        self.stiffness = float(stiffness)
        self.mu = mu
        # the saturating tyre this one linearises (a MagicFormula from a file), if any: the twin
        # that the linear model's validity is judged against; not part of the model's identity
        self.saturating = saturating

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Linear) and (self.stiffness, self.mu) == (other.stiffness, other.mu)

    def __hash__(self) -> int:
        return hash((NAME, self.stiffness, self.mu))

    def scaled(self, factor: float) -> Linear:
        """The same tyre with its stiffness (and its saturating twin's Ky) multiplied by ``factor``."""
        if factor == 1.0:
            return self
        twin = self.saturating.scaled(factor) if self.saturating is not None else None
        return Linear(self.stiffness * factor, self.mu, saturating=twin)

    def lateral_force(self, alpha: Expr, fz: Expr, stiffness_scale: Scalar = 1.0) -> Expr:
        return -self.stiffness * stiffness_scale * alpha

    def lateral_force_series(self, alpha: Expr, fz: Expr, stiffness_scale: Scalar = 1.0) -> Expr:
        """The force itself (already a polynomial in alpha)."""
        return self.lateral_force(alpha, fz, stiffness_scale)

    def cornering_stiffness(self, fz: Expr, stiffness_scale: Scalar = 1.0) -> Expr:
        return self.stiffness * stiffness_scale + 0 * fz

    def peak_force(self, fz: Expr) -> Expr:
        return (self.mu if self.mu is not None else float("inf")) * fz

    def friction_coefficient(self) -> float | None:
        return self.mu

    def describe(self) -> dict[str, Any]:
        out: dict[str, Any] = {"model": NAME}
        if self.mu is not None:
            out["mu"] = self.mu
        if self.saturating is not None:
            out["linearised_from"] = self.saturating.describe()
        return out
