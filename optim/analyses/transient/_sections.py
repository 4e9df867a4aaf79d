"""The transient stage's typed results, named as in results.json's ``transient`` section (SI units)."""
from __future__ import annotations

from dataclasses import dataclass

from optim.results import Section


@dataclass(frozen=True)
class StepSeries(Section):
    """A step response's time series (``models.transient.StepResponse``, its fields in its order); per-axle
    lists are n_times x n_axles."""

    time: list[float]  # s
    speed: float  # m/s
    steer: float  # rad, the steering input after the step
    beta: list[float]  # rad
    yaw_rate: list[float]  # rad/s
    lateral_acceleration: list[float]  # m/s^2
    slip_angles: list[list[float]]  # rad
    lateral_forces: list[list[float]]  # N
    wear_power: list[list[float]]  # N m/s
    wear_per_metre: list[list[float]]  # N m/m
    cumulative_wear: list[list[float]]  # N m


@dataclass(frozen=True)
class TransientRun(Section):
    """The step response at one speed [m/s]; per-axle lists: wear power [N m/s], wear [N m]."""

    speed: float
    settling_time: float  # s, 2 %
    response: StepSeries
    settled_wear_power: list[float]  # the steady state's (exact), not the last sample
    peak_wear_power: list[float]
    overshoot_percent: list[float]
    initial_wear_power: list[float]
    cumulative_wear: list[float]
    cumulative_wear_ratio_to_settled: list[float]  # against what the settled rate over the whole time would say


@dataclass(frozen=True)
class TransientCheck(Section):
    """One check of the claim's worst axle: what is checked, whether it holds, and the numbers' answer."""

    check: str
    holds: bool
    value: str


@dataclass(frozen=True)
class TransientSection(Section):
    """results.json ``transient``: step responses at the block's speeds and the claim's checks."""

    claim: str | None
    finding: str | None
    note: str | None
    axles: list[str]  # names
    steer: float  # rad, the step
    duration: float  # s
    runs: list[TransientRun]
    checks: list[TransientCheck]
    # comparison (step_steer, fixed_path) -> holds, empty without a claim to check: a map, as the variants'
    # verdicts per comparison, which the paper's summary and the web report read alike
    holds: dict[str, bool]
    verdict: str
