"""The type names of the models' casadi arguments.

Every model function takes whichever casadi matrix its caller builds with: ``ca.SX`` symbols (the
graphs built once per setup), ``ca.MX`` (the optimisation problems), ``ca.DM`` numbers (evaluation),
and floats or numpy arrays where a number will do. One call holds one symbolic kind (an SX and an MX
never meet: casadi refuses that at run time too), so the functions are generic over the kind.
casadi's stubs keep SX, MX and DM apart operator by operator, and a union of them would flag every
product of two arguments as an SX times an MX; the type checker therefore sees these names as Any,
and they say to the reader what an argument is.
"""
from __future__ import annotations

from typing import Any, TypeAlias

Expr: TypeAlias = Any
"""A casadi expression, ``ca.SX | ca.MX | ca.DM`` (a column per axle, a row of stations, a matrix)."""

Scalar: TypeAlias = Any
"""A scalar: a casadi expression (``ca.SX | ca.MX | ca.DM``, 1 x 1) or a float."""
