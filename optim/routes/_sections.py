"""The route stage's typed results: results.json ``route`` (a list of ``RouteEntry``) and
``route_duty_cycle`` (``RouteDutyCycle``), every field named as there (SI; km and g only where the key
says so).

Maps stay maps only where their keys are data the study chooses: a design's variable labels
(``DesignPoints``' values), a route's source metadata (``RouteSummary.info``: an OSM relation's tags, a
CSV's smoothing, the widened curves; its keys are the source's) and the convex bound's per-load-case
wear (``DutyBound.axle_wear``, by the block's load-case names). Values per design (baseline, duty
optimum, tread-life optimum, circle optimum) are ``ByDesign`` sections: a field per design, left out
of results.json where the run has no such design.
"""
from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, fields
from typing import Any

from optim.results import Section
from optim.runtime._deadline import Stopped

DESIGNS = ("baseline", "duty_optimum", "tread_life_optimum", "circle_optimum")


class ByDesign(Section):
    """One value per design the duty cycle evaluated, in ``DESIGNS``' order (results.json: an object keyed
    by design name, without the designs the run has not got)."""

    OPTIONAL = DESIGNS

    def items(self) -> Iterator[tuple[str, Any]]:
        """(design name, value) of the designs there are, in order."""
        return ((f.name, getattr(self, f.name)) for f in fields(self) if getattr(self, f.name) is not None)

    def names(self) -> list[str]:
        return [name for name, _ in self.items()]


@dataclass(frozen=True)
class DesignPoints(ByDesign):
    """Each design: variable label -> value (SI)."""

    baseline: dict[str, float] | None = None
    duty_optimum: dict[str, float] | None = None
    tread_life_optimum: dict[str, float] | None = None
    circle_optimum: dict[str, float] | None = None


@dataclass(frozen=True)
class DesignObjectives(ByDesign):
    """Each design's duty-cycle objective [J/m]; ``DesignResiduals`` (the same layout): each design's largest
    station residual (of M g) on Newton-solved stations."""

    baseline: float | None = None
    duty_optimum: float | None = None
    tread_life_optimum: float | None = None
    circle_optimum: float | None = None


DesignResiduals = DesignObjectives


@dataclass(frozen=True)
class FirstWorn(Section):
    """The first tyres to wear out on one route and load case."""

    route: str
    load_case: str
    axle: str
    km: float | None  # None: no friction work, the tread never wears


@dataclass(frozen=True)
class DesignFirstWorn(ByDesign):
    baseline: list[FirstWorn] | None = None
    duty_optimum: list[FirstWorn] | None = None
    tread_life_optimum: list[FirstWorn] | None = None
    circle_optimum: list[FirstWorn] | None = None


@dataclass(frozen=True)
class DutyLife(Section):
    """Over the whole duty cycle (route and load-case shares of distance): per-axle friction work and tread life."""

    friction_work_per_km: list[float]  # J/km per axle
    tread_life_km: list[float | None]  # per axle (None: never wears)
    first_worn_axle: str
    first_worn_km: float | None
    axles: list[str]
    tread_life_km_range: list[list[float | None]]  # per axle: [high abrasion, low abrasion]


@dataclass(frozen=True)
class DesignLives(ByDesign):
    baseline: DutyLife | None = None
    duty_optimum: DutyLife | None = None
    tread_life_optimum: DutyLife | None = None
    circle_optimum: DutyLife | None = None


@dataclass(frozen=True)
class DesignLockRefusals(ByDesign):
    """Each optimised design: the route x load cases whose first station needs more steer than a lock ([]: drivable)."""

    baseline: list[str] | None = None
    duty_optimum: list[str] | None = None
    tread_life_optimum: list[str] | None = None
    circle_optimum: list[str] | None = None


@dataclass(frozen=True)
class RouteSummary(Section):
    name: str
    share: float
    source: str  # segments, csv or osm
    distance: float  # m
    stations: int
    has_map: bool  # positions known: a map figure
    info: dict  # the source's metadata (its keys are the source's); ``min_radius``, ``speed_capping``, ``speed_warning``


@dataclass(frozen=True)
class LoadCaseSummary(Section):
    name: str
    share: float
    mass: float  # kg
    yaw_inertia: float  # kg m^2
    loads: list[float]  # N per axle
    note: str


@dataclass(frozen=True)
class DutySolve(Section):
    """IPOPT over the duty cycle (``optim.routes._duty.solve``, ``multistart``)."""

    x: list[float]
    objective: float
    objective_start: float
    status: str
    success: bool
    iterations: int
    hessian: str  # exact or limited-memory
    lock_stations: int | None = None  # with a steering lock: the curved stations held to it
    lock_rounds: int | None = None
    starts: int | None = None  # multistart: IPOPT runs, converged ones, their objectives' spread and optima
    converged: int | None = None
    objective_spread: float | None = None
    optima: list[list[float]] | None = None
    OPTIONAL = ("lock_stations", "lock_rounds", "starts", "converged", "objective_spread", "optima")


@dataclass(frozen=True)
class AbrasionUsed(Section):
    """The abrasion coefficient [mg/kJ] the rubber loss and tread life use, with its band and source."""

    driving: str | None
    coefficient_mg_per_kJ: float
    low_mg_per_kJ: float
    high_mg_per_kJ: float
    source: str


@dataclass(frozen=True)
class TreadGeometry(Section):
    """Per axle: tread depth, width and diameter [m] with where each came from, tyre count; rubber density [kg/m^3]."""

    tread_depth: list[float]
    tread_width: list[float]
    tread_width_from: list[str]
    diameter: list[float]
    diameter_from: list[str]
    count: list[float]
    density: float
    axles: list[str]


@dataclass(frozen=True)
class TrialPoint(Section):
    x: list[float]
    objective: float
    feasible: bool


@dataclass(frozen=True)
class PolishedPoint(Section):
    x: list[float]
    objective: float
    status: str
    success: bool
    iterations: int


@dataclass(frozen=True)
class GlobalCheck(Section):
    """``route.global_check``: optuna's TPE over the bounds, IPOPT from its best trial, against IPOPT's optimum."""

    sampler: str
    trials: int
    seed: int
    feasible_trials: int
    best_trial: TrialPoint
    polish: PolishedPoint
    ipopt_objective: float
    relative_gap: float  # > 0: the polished TPE point is lower than IPOPT's optimum
    design_distance: float
    agrees: bool
    tolerance: float


@dataclass(frozen=True)
class BoundBasis(Section):
    """What the route bound is built on, and whether it bounds the study's objective (with the reason where not)."""

    tyre_model: str
    kinematics: str
    measure: str
    measure_basis: str
    applies: bool
    reason: str | None = None
    OPTIONAL = ("reason",)


@dataclass(frozen=True)
class DutyBound(Section):
    """The convex bound at the main design (``optim.analyses.bound._engine.route_bound``), beside its objective."""

    measure: str
    aggregate: str
    status: str
    fun: float  # the bound per metre in the measure's unit
    steerable: list[str]
    axle_wear: dict[str, list[float]]  # load case -> per axle, at the bound's steering
    equilibrium_residual: float
    stations: int
    solver: str
    design: str
    objective: float
    gap_percent: float | None  # None: no cornering wear on the routes, no gap to state
    basis: BoundBasis
    longitudinal_work: bool  # the axles' longitudinal work at the design is a constant of the program
    kinematics: str | None = None  # on the exact kinematics: the bound's (small_angle) and the study's
    study_kinematics: str | None = None
    applies: bool | None = None
    OPTIONAL = ("kinematics", "study_kinematics", "applies")

    @classmethod
    def from_dict(cls, d: dict) -> DutyBound | DutyBoundStopped:  # type: ignore[override]  # either, as results.json holds
        return DutyBoundStopped.from_dict(d) if "stopped" in d else super().from_dict(d)


@dataclass(frozen=True)
class DutyBoundStopped(Section):
    """The convex bound's solver reached its time limit: no bound."""

    measure: str
    status: str
    solver: str
    design: str
    objective: float
    stopped: Stopped
    kinematics: str | None = None  # as ``DutyBound``'s
    study_kinematics: str | None = None
    applies: bool | None = None
    OPTIONAL = ("kinematics", "study_kinematics", "applies")


@dataclass(frozen=True)
class DutyScan(Section):
    """One design variable: the duty-cycle objective on a grid over its bounds (brute-force evidence)."""

    variable: str
    grid: list[float]
    objective: list[float]
    feasible: list[bool]  # the study's constraints met and every station in a steady state
    grid_best: float
    grid_best_objective: float
    without_steady_state: list[float] | None = None
    ipopt_at_or_below_grid: bool | None = None
    OPTIONAL = ("without_steady_state", "ipopt_at_or_below_grid")


@dataclass(frozen=True, kw_only=True)
class Verdict(Section):
    """Does the circle's finding survive the duty cycle? The worst axle at the baseline, and the optimum's place."""

    circle_worst_axle: str | None = None  # the core's maneuver is a circle
    duty_worst_axle: str
    duty_wear_per_m_baseline: list[float]
    duty_optimum_interior: bool | None = None  # with the duty and the circle's optima
    circle_optimum_interior: bool | None = None
    same_direction_as_circle: bool | None = None
    circle_optimum_extra_percent: float | None = None
    circle_spread_percent: float | None = None  # one variable, the core's scan of it
    duty_spread_percent: float | None = None
    OPTIONAL = ("circle_worst_axle", "duty_optimum_interior", "circle_optimum_interior", "same_direction_as_circle",
                "circle_optimum_extra_percent", "circle_spread_percent", "duty_spread_percent")


@dataclass(frozen=True)
class RouteDutyCycle(Section):
    """results.json ``route_duty_cycle``: the duty cycle's designs, objectives, solvers, tread life and verdict."""

    measure: str
    aggregate: str
    routes: list[RouteSummary]
    load_cases: list[LoadCaseSummary]
    designs: DesignPoints
    objective: DesignObjectives  # duty-cycle objective [J/m]
    solver: DutySolve | None
    tread_life_solver: DutySolve | None
    abrasion_mg_per_kJ: AbrasionUsed
    tyres: TreadGeometry
    first_worn: DesignFirstWorn
    duty_cycle_life: DesignLives
    global_check: GlobalCheck | None = None  # with route.global_check
    bound: DutyBound | DutyBoundStopped | None = None
    scan: DutyScan | None = None  # one design variable
    verdict: Verdict | None = None
    station_residual: DesignResiduals | None = None  # Newton-solved stations
    steering_lock: DesignLockRefusals | None = None  # with design variables
    OPTIONAL = ("global_check", "bound", "scan", "station_residual", "steering_lock")


@dataclass(frozen=True)
class AxleWear(Section):
    """One axle over one route and load case (J, J/km, g per 1000 km, kg, km)."""

    name: str
    friction_work: float
    lateral_friction_work: float
    longitudinal_friction_work: float
    friction_work_per_km: float
    friction_work_per_km_per_tyre: float
    wear: float  # Eq. 11 index over the route (S = 1 m)
    rubber_loss_g_per_1000km: float
    rubber_loss_g_per_1000km_range: list[float]  # low, high abrasion
    tread_mass_kg: float
    tread_life_km: float | None  # None: no friction work, the tread never wears here
    tread_life_km_range: list[float | None]  # high, low abrasion


@dataclass(frozen=True)
class AxleWearShort(Section):
    name: str
    friction_work: float
    wear: float
    rubber_loss_g_per_1000km: float
    tread_life_km: float | None


@dataclass(frozen=True)
class BaselineWear(Section):
    """The same route and load case at the baseline design (short)."""

    axles: list[AxleWearShort]
    first_worn_axle: str
    first_worn_km: float | None


@dataclass(frozen=True)
class LowSpeedShare(Section):
    """The share of the route's friction work from tight and from slow stations, beside their share of the distance."""

    radius_below_15_m: float
    speed_below_20_kmh: float
    distance_share_radius_below_15_m: float
    distance_share_speed_below_20_kmh: float


@dataclass(frozen=True)
class WheelSide(Section):
    """One side's wheels of an axle over the route [J] and per km [J/km] (two-track model)."""

    lateral: float
    twin_scrub: float
    longitudinal: float  # its share of the axle's traction and braking work plus twin scrub
    lateral_per_km: float
    longitudinal_per_km: float
    twin_scrub_per_km: float


@dataclass(frozen=True)
class AxleWheels(Section):
    axle: str
    outer: WheelSide
    inner: WheelSide


@dataclass(frozen=True)
class RouteEntry(Section):
    """results.json ``route`` is a list of these: one route x load case at the main design (SI; per axle in ``axles``)."""

    route: str
    load_case: str
    route_share: float
    load_case_share: float
    distance: float  # m
    axles: list[AxleWear]
    first_worn_axle: str
    first_worn_km: float | None
    design: str  # which design: duty_optimum or baseline
    baseline: BaselineWear
    low_speed_share: LowSpeedShare
    kinematics: str  # the study vehicle's: exact or small_angle
    wheel_friction_work: list[AxleWheels] | None = None  # two-track model
    OPTIONAL = ("wheel_friction_work",)


@dataclass(frozen=True)
class Evaluated:
    """One design's evaluation on every route and load case (``optim.routes._evaluate.entries``), before the
    stage names its design and adds the baseline, the shares and the wheels."""

    route: str
    load_case: str
    route_share: float
    load_case_share: float
    distance: float
    axles: list[AxleWear]
    first_worn_axle: str
    first_worn_km: float | None
