"""The fit of one abrasion coefficient to the measured tests: each test's friction work per wheel, the
coefficient on the logarithms (``_proving_ground.fit_log``) and each test's errors against the measurement."""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from models.proving_ground import Car
from optim.analyses.abrasion_validation._proving_ground import fit_log, test_work

if TYPE_CHECKING:
    from optim.analyses.abrasion_validation._proving_ground import Data
    from optim.analyses.abrasion_validation._spec import AbrasionValidationSpec
    from optim.study import Study

KEY = "abrasion_validation"
GOAL = 0.25  # relative error the cross-validation must stay within


def car_of(study: Study, data: Data) -> Car:
    """The study's two-axle vehicle as ``models.proving_ground.Car`` (tyres: each axle's file where it has one)."""
    block: AbrasionValidationSpec = study.block(KEY)
    front, rear = study.vehicle.axles
    assert block.slip_stiffness_per_load is not None, "the stage's check refuses a block without it"
    tyre = [getattr(a.tyre, "saturating", None) or a.tyre for a in (front, rear)]
    return Car(mass=study.vehicle.mass, wheelbase=front.x - rear.x, front_share=front.load / (front.load + rear.load),
               cg_height=study.vehicle.cg_height, track=front.track_width or 1.5, tyre_front=tyre[0], tyre_rear=tyre[1],
               slip_stiffness_per_load=block.slip_stiffness_per_load, drag_area=data.drag_area,
               rolling_resistance=block.rolling_resistance, rotating_fraction=block.rotating_fraction,
               brake_front=block.brake_front)


def pct(p: float, m: float) -> float:
    return 100.0 * (p / m - 1.0)


@dataclass(frozen=True)
class TestWork:
    """One test at one lateral limit: friction work per wheel [kJ/km] (front, rear: means of the axle's two wheels)."""

    lateral: list[float]
    longitudinal: list[float]  # traction and braking together
    traction: list[float]
    braking: list[float]
    distance_km: float
    changed: list[dict]  # the sectors made drivable (``_proving_ground.sector_pieces``)
    peak: float  # the largest lateral acceleration driven [m/s^2]

    @property
    def work(self) -> list[float]:
        """Lateral and longitudinal together, front and rear."""
        return [a + b for a, b in zip(self.lateral, self.longitudinal)]


def evaluate(car: Car, data: Data, tests: list[str], limit: float, substeps: int) -> dict[str, TestWork]:
    """Per test: per-wheel friction work [kJ/km] (front, rear means), distance and changes; at one lateral limit."""
    out = {}
    for t in tests:
        w = test_work(car, data, t, limit, substeps)
        lat, lon = w["lateral"] / 1000.0, w["longitudinal"] / 1000.0
        tr, br = w["traction"] / 1000.0, w["braking"] / 1000.0
        out[t] = TestWork([lat[:2].mean(), lat[2:].mean()], [lon[:2].mean(), lon[2:].mean()], [tr[:2].mean(), tr[2:].mean()],
                          [br[:2].mean(), br[2:].mean()], w["distance_km"], w["changed"], w["peak_lateral_acceleration"])
    return out


def fit(data: Data, works: dict[str, TestWork], tests: list[str]) -> float:
    """The coefficient [mg/kJ] of least squares on the logarithms of the tests' per-wheel abrasion."""
    measured = [data.measured[t][a] for t in tests for a in ("front", "rear")]
    return fit_log(measured, [works[t].work[i] for t in tests for i in (0, 1)])


def errors(data: Data, works: dict[str, TestWork], k: float, tests: list[str]) -> tuple[dict, dict]:
    """Per test, the error [%] of the predicted four-wheel abrasion and of the front-to-rear ratio."""
    total = {t: pct(2 * k * sum(works[t].work), data.measured[t]["total"]) for t in tests}
    ratio = {t: pct(works[t].work[0] / works[t].work[1], data.measured[t]["front"] / data.measured[t]["rear"])
             for t in tests}
    return total, ratio
