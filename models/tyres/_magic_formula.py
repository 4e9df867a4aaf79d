"""PAC2002 Magic Formula, pure side slip, camber 0 (Pacejka, Tire and Vehicle Dynamics, 2nd ed., ch. 4).

Per tyre, vertical load Fz [N], slip angle alpha [rad] (TYDEX/ISO: PKY1 < 0, so
Fy is about Ky*alpha with Ky < 0, i.e. our F = -C*alpha with C = -Ky)::

    Fz0'    = FNOMIN * LFZO,            dfz = (Fz - Fz0') / Fz0'
    SHy     = (PHY1 + PHY2 dfz) LHY,    alpha_y = alpha + SHy
    Cy      = PCY1 LCY
    Dy      = (PDY1 + PDY2 dfz) LMUY Fz
    Ey      = (PEY1 + PEY2 dfz) (1 - PEY3 sign(alpha_y)) LEY
    Ky      = PKY1 Fz0' sin(2 atan(Fz / (PKY2 Fz0'))) LKY
    By      = Ky / (Cy Dy)
    SVy     = Fz (PVY1 + PVY2 dfz) LVY LMUY
    Fy      = Dy sin(Cy atan(By alpha_y - Ey (By alpha_y - atan(By alpha_y)))) + SVy

sign(alpha_y) is taken exactly as the formula says. It is no loss of
smoothness where it matters: the jump of Ey multiplies
``By alpha_y - atan(By alpha_y) = O(alpha_y^3)``, so Fy is twice continuously
differentiable at alpha_y = 0 (only its third derivative jumps) and Newton and
IPOPT see exact first and second derivatives everywhere. The camber terms
(PDY3, PEY4, PKY3, PHY3, PVY3, PVY4) vanish at camber 0.

``stiffness_scale`` multiplies Ky (like LKY): it is how a cornering-stiffness
design variable acts on a Magic Formula axle. ``scaled(k)`` is the same tyre with
LKY multiplied by k, so a designed vehicle carries its stiffness in its tyres.
"""
from __future__ import annotations

from dataclasses import replace
from functools import cache
from typing import Any

import casadi as ca

from models._types import Expr, Scalar
from models.tyres._tir import Dimensions, Pac2002Lateral

NAME = "magic_formula"


class MagicFormula:
    """A PAC2002 tyre; hashable (its coefficients are constants of the casadi graphs)."""

    name = NAME

    def __init__(self, coefficients: Pac2002Lateral, file: str | None = None, sha256: str | None = None,
                 dimensions: Dimensions | None = None) -> None:
        self.c = coefficients
        self.file = file
        self.sha256 = sha256
        self.dimensions = dimensions or Dimensions()  # not part of equality: the force does not use it
        self.stiffness_scale = 1.0  # LKY of the file times this (a design's stiffness, ``scaled``)

    def scaled(self, factor: float) -> MagicFormula:
        """The same tyre with Ky (LKY) multiplied by ``factor``: a designed cornering stiffness."""
        if factor == 1.0:
            return self
        out = MagicFormula(replace(self.c, LKY=self.c.LKY * factor), self.file, self.sha256, self.dimensions)
        out.stiffness_scale = self.stiffness_scale * factor
        return out

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MagicFormula) and self.c == other.c

    def __hash__(self) -> int:
        return hash(self.c)

    def _load_terms(self, fz: Expr) -> tuple[Expr, Expr, Expr]:
        c = self.c
        fz0 = c.FNOMIN * c.LFZO
        dfz = (fz - fz0) / fz0
        u = fz / (c.PKY2 * fz0)
        ky = c.PKY1 * fz0 * (2 * u / (1 + u * u)) * c.LKY  # sin(2 atan u), exactly: no transcendental function
        dy = (c.PDY1 + c.PDY2 * dfz) * c.LMUY * fz
        return dfz, ky, dy

    def lateral_force(self, alpha: Expr, fz: Expr, stiffness_scale: Scalar = 1.0) -> Expr:
        """Fy [N] of one tyre at slip angle alpha [rad] and load fz [N]."""
        if _symbolic_scalars(alpha, fz, stiffness_scale):
            return _force_function(self)(alpha, fz, stiffness_scale)
        return self._lateral_force(alpha, fz, stiffness_scale)

    def _lateral_force(self, alpha: Expr, fz: Expr, stiffness_scale: Scalar = 1.0) -> Expr:
        c = self.c
        dfz, ky, dy = self._load_terms(fz)
        ky = ky * stiffness_scale
        cy = c.PCY1 * c.LCY
        alpha_y = alpha + (c.PHY1 + c.PHY2 * dfz) * c.LHY
        ey = (c.PEY1 + c.PEY2 * dfz) * (1 - c.PEY3 * ca.sign(alpha_y)) * c.LEY
        by = ky / (cy * dy)
        x = by * alpha_y
        svy = fz * (c.PVY1 + c.PVY2 * dfz) * c.LVY * c.LMUY
        return dy * ca.sin(cy * ca.atan(x - ey * (x - ca.atan(x)))) + svy

    def lateral_force_series(self, alpha: Expr, fz: Expr, stiffness_scale: Scalar = 1.0) -> Expr:
        """Fy's Taylor polynomial in alpha_y to the fifth order [N], x = By alpha_y::

            Fy ~ SVy + Ky alpha_y (1 - k3 x^2 + k5 x^4),   a3 = (1 + Ey) / 3,   a5 = (3 + 8 Ey) / 15,
            k3 = a3 + Cy^2 / 6,   k5 = a5 + Cy^2 a3 / 2 + Cy^4 / 120

        (atan x = x - x^3/3 + x^5/5, so atan(x - Ey (x - atan x)) = x - a3 x^3 + a5 x^5, and
        sin(Cy u) = Cy u - (Cy u)^3/6 + (Cy u)^5/120; Dy Cy By = Ky). Rational in alpha: no
        transcendental function. A start for Newton's method on the formula itself (``models.nonlinear``),
        good while |x| is well below 1 (tested against the formula)."""
        c = self.c
        dfz, ky, dy = self._load_terms(fz)
        ky = ky * stiffness_scale
        cy = c.PCY1 * c.LCY
        alpha_y = alpha + (c.PHY1 + c.PHY2 * dfz) * c.LHY
        ey = (c.PEY1 + c.PEY2 * dfz) * (1 - c.PEY3 * ca.sign(alpha_y)) * c.LEY
        x = ky / (cy * dy) * alpha_y
        a3 = (1 + ey) / 3
        k3 = a3 + cy**2 / 6
        k5 = (3 + 8 * ey) / 15 + cy**2 * a3 / 2 + cy**4 / 120
        x2 = x * x
        svy = fz * (c.PVY1 + c.PVY2 * dfz) * c.LVY * c.LMUY
        return ky * alpha_y * (1 - x2 * (k3 - k5 * x2)) + svy

    def cornering_stiffness(self, fz: Expr, stiffness_scale: Scalar = 1.0) -> Expr:
        """C = -Ky [N/rad] of one tyre (the slope -dFy/dalpha at alpha_y = 0)."""
        return -self._load_terms(fz)[1] * stiffness_scale

    def peak_force(self, fz: Expr) -> Expr:
        """|Dy| [N]: the largest |Fy - SVy| of one tyre at load fz."""
        return ca.fabs(self._load_terms(fz)[2])

    def friction_coefficient(self) -> float:
        """|PDY1| LMUY: the peak friction coefficient at the nominal load."""
        return abs(self.c.PDY1) * self.c.LMUY

    def describe(self) -> dict[str, Any]:
        out: dict[str, Any] = {"model": NAME, "file": self.file, "sha256": self.sha256}
        if self.stiffness_scale != 1.0:
            out["stiffness_scale"] = self.stiffness_scale  # the file's LKY times this
        return out


def _symbolic_scalars(*args: Scalar) -> bool:
    """All arguments scalars and one of them a casadi symbol: the tyre's Function applies."""
    return (any(isinstance(a, (ca.SX, ca.MX)) for a in args)
            and all(not hasattr(a, "numel") or a.numel() == 1 for a in args))


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _force_function(tyre: MagicFormula) -> ca.Function:
    """One tyre's Fy(alpha, Fz, stiffness_scale) as a casadi Function, built once per coefficient set.

    Written out op by op, a call costs about 0.6 ms (each operation crosses into casadi); calling the
    Function on symbols inlines the same expression graph at C++ speed, with the same values.
    """
    alpha, fz, scale = ca.SX.sym("alpha"), ca.SX.sym("fz"), ca.SX.sym("stiffness_scale")
    return ca.Function("pac2002_fy", [alpha, fz, scale], [tyre._lateral_force(alpha, fz, scale)])
