"""The ``abrasion_validation`` block: which tests, the lateral limit bends are widened to, the car's rest."""
from __future__ import annotations

from typing import Annotated

from pydantic import Field

from optim.analyses.abrasion_validation._proving_ground import TESTS, TestName
from optim.routes._spec import NonNegative, Positive, Strict


class AbrasionValidationSpec(Strict):
    """``abrasion_validation:`` block: measured abrasion against the friction-work model, one coefficient."""

    data: str = "leon-t-idiada"  # folder of the CSV files, relative to the study file
    tests: Annotated[list[TestName], Field(min_length=1, max_length=3)] = list(TESTS)
    lateral_limit: Annotated[float, Field(gt=0, le=10)] = 4.0  # m/s^2: steeper bends are widened to it
    sensitivity_limits: Annotated[list[Annotated[float, Field(gt=0, le=10)]], Field(max_length=8)] = [3.0, 4.0, 5.0, 6.0]
    slip_stiffness_per_load: Positive | None = None  # longitudinal; default: the front tyre file's PKX1
    rolling_resistance: NonNegative = 0.009  # c_rr: EU label class C of C1 tyres is 7.8-9.0 N/kN
    rotating_fraction: Annotated[float, Field(ge=0, le=0.5)] = 0.14  # RIVM's constants: 0.13-0.15
    brake_front: Annotated[float, Field(ge=0, le=1)] = 0.7  # front share of braking (estimate)
    substeps: Annotated[int, Field(ge=1, le=200)] = 20
