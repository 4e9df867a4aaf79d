"""The typed section of the validation against measured abrasion: results.json ``abrasion_validation``."""
from __future__ import annotations

from dataclasses import dataclass

from optim.results import Section


@dataclass(frozen=True)
class TestRow(Section):
    """One test: friction work per wheel [kJ/km] (front, rear: means of the axle's two wheels), measured and
    predicted abrasion per wheel [mg/km], four wheels and the front-to-rear ratio."""

    test: str
    distance_km: float
    lateral_kJ_per_km: list[float]  # front, rear
    longitudinal_kJ_per_km: list[float]  # traction and braking together
    traction_kJ_per_km: list[float]  # driving force: acceleration, rolling resistance, drag
    braking_kJ_per_km: list[float]
    measured_mg_per_km: list[float]  # front, rear (per wheel)
    predicted_mg_per_km: list[float]
    error_percent: list[float]
    measured_total: float
    predicted_total: float
    total_error_percent: float
    measured_ratio: float
    predicted_ratio: float
    ratio_error_percent: float
    peak_lateral_acceleration: float


# the per-test maps below (test name -> number) stay maps: their keys are the block's tests, which the
# study chooses (``tests:``), so they are data, not fields
@dataclass(frozen=True)
class CrossRow(Section):
    """The coefficient fitted on one test alone, and each test's errors predicted with it."""

    fitted_on: str
    coefficient_mg_per_kJ: float
    total_error_percent: dict[str, float]  # predicted test -> error of its four-wheel abrasion
    ratio_error_percent: dict[str, float]


@dataclass(frozen=True)
class LimitRow(Section):
    """The fit with the bends widened to another lateral limit [m/s^2]."""

    lateral_limit: float
    coefficient_mg_per_kJ: float
    total_error_percent: dict[str, float]  # test -> error
    ratio_error_percent: dict[str, float]
    distance_km: dict[str, float]  # test -> its distance at this limit


@dataclass(frozen=True)
class Widened(Section):
    """A bend too sharp for the lateral limit at its highest speed, widened to it."""

    radius: float  # [m]
    length: float  # [m]
    asked: float  # the lateral acceleration the tabulated bend asks [m/s^2]


@dataclass(frozen=True)
class Compressed(Section):
    """A sector whose speed changes need more than its length, compressed to it."""

    needed: float  # [m]
    length: float  # [m]


@dataclass(frozen=True)
class ChangedSector(Section):
    """A tabulated sector made drivable (``_proving_ground.sector_pieces``)."""

    test: str
    section: str
    sector: str
    widened: Widened | None = None
    compressed: Compressed | None = None
    OPTIONAL = ("widened", "compressed")


@dataclass(frozen=True)
class CarBasis(Section):
    """The two-axle vehicle the friction work is computed for (``models.proving_ground.Car``), SI."""

    vehicle: str  # the study's preset
    mass: float
    wheelbase: float
    front_share: float  # of the weight on the front axle
    cg_height: float
    track: float
    tyre: str | None  # the front axle's tyre file
    slip_stiffness_per_load: float
    drag_area: float
    rolling_resistance: float
    rotating_fraction: float
    brake_front: float


@dataclass(frozen=True)
class ValidationSection(Section):
    coefficient_mg_per_kJ: float
    lateral_limit: float
    tests: list[TestRow]
    cross_validation: list[CrossRow]
    sensitivity: list[LimitRow]
    goal_met: bool
    misses: list[str]  # sentences
    changed_sectors: list[ChangedSector]  # how the tabulated sectors were made drivable
    car: CarBasis
