"""Tyre models behind one interface (``TyreModel``); one module each.

A tyre model gives one tyre's lateral force Fy(alpha, Fz) [N] in the TYDEX/ISO
convention (about -C alpha at small slip), its small-slip cornering stiffness
C(Fz) = -dFy/dalpha [N/rad], and its peak force [N], all as casadi
expressions. ``stiffness_scale`` multiplies the cornering stiffness: design
variables on an axle's stiffness act through it. Adding a model means adding a
module and an entry in ``MODELS``.
"""
from __future__ import annotations

from typing import Protocol

from models._types import Expr, Scalar
from models.tyres import _linear as linear
from models.tyres import _magic_formula as magic_formula
from models.tyres._linear import Linear
from models.tyres._magic_formula import MagicFormula
from models.tyres._tir import Dimensions, Pac2002Lateral, TirError, dimensions, parse

MODELS = {linear.NAME: Linear, magic_formula.NAME: MagicFormula}


class TyreModel(Protocol):
    name: str

    def lateral_force(self, alpha: Expr, fz: Expr, stiffness_scale: Scalar = 1.0) -> Expr: ...

    def lateral_force_series(self, alpha: Expr, fz: Expr, stiffness_scale: Scalar = 1.0) -> Expr: ...

    def cornering_stiffness(self, fz: Expr, stiffness_scale: Scalar = 1.0) -> Expr: ...

    def peak_force(self, fz: Expr) -> Expr: ...

    def scaled(self, factor: float) -> TyreModel: ...

    def friction_coefficient(self) -> float | None: ...

    def describe(self) -> dict: ...


__all__ = ["MODELS", "Dimensions", "Linear", "MagicFormula", "Pac2002Lateral", "TirError", "TyreModel", "dimensions", "parse"]
