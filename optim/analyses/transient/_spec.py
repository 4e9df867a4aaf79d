"""The ``transient:`` block of a study file: a step response at some speeds, with cumulative wear."""
from __future__ import annotations

from typing import Annotated

from pydantic import Field

from optim.analyses.variants._spec import ExpectSpec
from optim.schema import Real, Strict, Text


class TransientSpec(Strict):
    """Step response (seed Fig. 2a/5a) at some speeds, with cumulative wear."""

    speeds_kmh: Annotated[list[Real("speed_kmh")], Field(min_length=1, max_length=6)]
    duration: Real("duration") = 3.0  # s
    points: Annotated[int, Field(ge=11, le=5001)] = 301
    claim: Text = ""
    finding: Text = ""
    note: Text = ""
    expect: ExpectSpec | None = None  # worst_axle only: in settled wear rate and in cumulative wear
