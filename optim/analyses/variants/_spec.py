"""The ``variants:`` block of a study file (pydantic, strict; ``optim.schema``'s field types), and the
expectations (``ExpectSpec``) a variant case or a transient block checks against the numbers."""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from models.maneuvers import SPEED_KINDS
from optim.schema import AxleName, Name, Real, Slug, SpeedKind, Strict, Text, VariableName, in_range, short_list


class ModificationSpec(Strict):
    """One change of the base vehicle: a design-variable kind set to ``value`` (SI) or to ``scale`` times its original."""

    name: VariableName
    axle: AxleName | None = None
    value: Real("limit") | None = None
    scale: Real("scale") | None = None

    @model_validator(mode="after")
    def _one(self) -> ModificationSpec:
        if (self.value is None) == (self.scale is None):
            raise ValueError("give exactly one of value or scale")
        problem = in_range(self.name, self.value) if self.value is not None else None
        if problem:
            raise ValueError(f"value: {problem}")
        return self


class ExpectSpec(Strict):
    """What the paper's claim says about one case, checked against the numbers."""

    worst_axle: Slug | None = None  # this axle wears most at every speed
    change: Literal["lower", "higher", "none", "not_lower"] | None = None  # against the reference; not_lower: no improvement beyond the tolerance
    about_percent: Real("percent") | None = None  # total change of ``axles`` is about this [%]
    axles: short_list(Slug, key="axles") | None = None  # default: all
    change_of: Literal["each", "total"] = "each"  # ``change`` of each listed axle, or of their total
    optimum: Literal["below", "above"] | None = None  # optimised case: every design variable strictly inside its bounds and below/above the original
    tolerance_percent: Annotated[Real("percent"), Field(gt=0)] = 2.0  # |change| within this is "none"; about_percent within this

    @model_validator(mode="after")
    def _something(self) -> ExpectSpec:
        if self.worst_axle is None and self.change is None and self.about_percent is None and self.optimum is None:
            raise ValueError("an expectation needs worst_axle, change, about_percent or optimum")
        return self


class VariantSpec(Strict):
    name: Name
    modify: short_list(ModificationSpec) = []
    optimise: bool = False  # optimise the design block on this variant, under each kind
    expect: ExpectSpec | short_list(ExpectSpec) | None = None


class VariantSweepSpec(Strict):
    """Sweep one preset number the paper does not give; the whole comparison is redone at each value."""

    modify: ModificationSpec  # its value or scale is the sweep's centre (for the label only)
    values: short_list(Real("limit"), 2)  # each used as value (or as scale if modify has scale)
    label: Text = ""
    focus: Name | None = None

    @model_validator(mode="after")
    def _physical(self) -> VariantSweepSpec:
        quantity = "scale" if self.modify.scale is not None else self.modify.name
        for x in self.values:
            problem = in_range(quantity, x)
            if problem:
                raise ValueError(f"values: {problem}")
        return self  # case whose per-axle numbers are plotted (default: base, or the first with expect)


class VariantsSpec(Strict):
    """Base vehicle plus named variants on the same maneuver, under both comparisons."""

    claim: Annotated[Text, Field(min_length=1)]
    finding: Text = ""  # short label for summaries, e.g. "Fig. 3"
    note: Text = ""  # the physical reason in words, added to the computed verdict
    kinds: short_list(SpeedKind, 1) = list(SPEED_KINDS)
    radius: Real("radius") | Literal["matched"] = "matched"  # fixed_path radius [m]; matched: the base's step-steer circle at each speed
    reference: Name | None = None  # case the changes are against (default: base)
    base_optimise: bool = False  # the base itself at the optimum of the design block
    base_expect: ExpectSpec | short_list(ExpectSpec) | None = None
    items: short_list(VariantSpec, key="variants") = []
    sensitivity: VariantSweepSpec | None = None
