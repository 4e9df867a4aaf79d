"""Typed results of a study, named as in ``results.json`` (SI units).

Each object's ``to_dict()`` is exactly its ``results.json`` section: ``SolveResult.to_dict()`` holds
``study``, ``description``, ``vehicle``, ``maneuver``, ``objective_spec``, ``baseline`` and, with a
design block, ``optimum``, ``scan``, ``constraints`` and ``compare``. Field names follow
scipy.optimize and python-control (``x``, ``fun``, ``status``, ``success``, ``iterations``).
"""
from __future__ import annotations

import functools
import sys
import types
import typing
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar

from models.vehicle import Vehicle
from optim.solvers import OptimizeResult

if TYPE_CHECKING:  # not at run time: the study's resolution imports the stages, which import this module
    from optim.study import Maneuver


def plain(value: Any) -> Any:  # noqa: ANN401 - any result, as JSON holds it
    """A result as results.json holds it: typed results by their ``to_dict()``, lists and dicts of them."""
    if hasattr(value, "to_dict"):
        return value.to_dict()
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    return value


def _typed(hint: Any, value: Any) -> Any:  # noqa: ANN401 - a type hint and what results.json holds
    """``value`` (as results.json holds it) as the type ``hint`` names: sections, lists and dicts of them."""
    if value is None:
        return None
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return _typed(next(a for a in args if a is not type(None)), value)
    if origin is list and args:
        return [_typed(args[0], v) for v in value]
    if origin is dict and len(args) == 2:
        return {k: _typed(args[1], v) for k, v in value.items()}
    if isinstance(hint, type) and hasattr(hint, "from_dict") and isinstance(value, dict):
        return hint.from_dict(value)
    return value


@functools.cache  # pure memo: a section class's fields and hints; the classes are few and fixed
def _layout(cls: type) -> tuple[dict, list]:
    """(type hints, field names but ``extra``) of a section class: resolved once (per search trial otherwise)."""
    # ``Maneuver`` (SolveResult's) resolves from optim.study, loaded wherever a study was: not imported here (see above)
    study = vars(sys.modules["optim.study"]) if "optim.study" in sys.modules else {}
    return typing.get_type_hints(cls, localns=study), [f.name for f in fields(cls) if f.name != "extra"]


S = TypeVar("S", bound="Section")


class Section:
    """``to_dict()``: every field in order, nested results as dicts; optional fields left out when None.

    ``from_dict(d)`` reads a section back from what ``to_dict`` (results.json) holds, nested sections typed.
    """

    OPTIONAL: tuple = ()
    __dataclass_fields__: ClassVar[dict]  # every section is a dataclass

    def to_dict(self) -> dict:
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "extra":
                out.update(value)
            elif not (value is None and f.name in self.OPTIONAL):
                out[f.name] = plain(value)
        return out

    @classmethod
    def from_dict(cls: type[S], d: dict) -> S:
        hints, names = _layout(cls)  # type: ignore[arg-type]  # a class is hashable; mypy reads Section's __hash__ as unbound
        kw = {k: _typed(hints[k], d[k]) for k in names if k in d}
        kw.update({k: None for k in cls.OPTIONAL if k not in d})  # left out of results.json when None
        rest = {k: v for k, v in d.items() if k not in names}
        if any(f.name == "extra" for f in fields(cls)):
            kw["extra"] = rest
        elif rest:
            raise ValueError(f"{cls.__name__} has no field {', '.join(rest)}")
        return cls(**kw)


@dataclass(frozen=True)
class Handling(Section):
    """Handling metrics of one design (``models.handling.handling_summary``, SI): ``understeer_gradient``
    [rad s^2/m], ``equivalent_wheelbase`` [m], ``characteristic_speed`` [m/s] (None unless it understeers),
    ``critical_speed`` [m/s] (None unless it oversteers); per speed ``yaw_rate_gain`` [1/s] and the
    eigenvalues of the lateral dynamics (real and imaginary parts [1/s])."""

    understeer_gradient: float
    equivalent_wheelbase: float
    characteristic_speed: float | None
    critical_speed: float | None
    yaw_rate_gain: list[float]
    eigenvalues_real: list[list[float]]
    eigenvalues_imag: list[list[float]]


@dataclass(frozen=True)
class Evaluation(Section):
    """Steady states of one design at the study's speeds.

    Per speed: ``steer`` [rad], ``beta`` [rad], ``yaw_rate`` [rad/s], ``lateral_acceleration``
    [m/s^2]; per speed and axle (n_speeds x n_axles): ``slip_angles`` [rad], ``lateral_forces`` [N],
    ``wear`` [N m per m]; ``axle_wear``: each axle's speed-weighted wear; ``objective`` [N m];
    ``handling``: understeer gradient, critical speed, ... (``models.handling.handling_summary``);
    ``axles``: the axles' names, in the order of every per-axle list.
    """

    steer: list
    beta: list
    yaw_rate: list
    lateral_acceleration: list
    slip_angles: list
    lateral_forces: list
    wear: list
    axle_wear: list
    objective: float
    handling: Handling
    extra: dict = field(default_factory=dict)  # outputs a model adds beyond these (kept in results.json)
    axles: list | None = None  # axle names, front to rear: the columns of the per-axle lists
    OPTIONAL = ("axles",)

    def axle_wear_by_name(self) -> dict:
        """``{axle name: speed-weighted wear [N m]}``."""
        return dict(zip(self.axles or [], self.axle_wear))


@dataclass(frozen=True)
class BeyondBounds(Section):
    """IPOPT again with each bound the optimum sits on moved out by its variable's range (a positive
    quantity's lower bound at most halved), the study's constraints kept: whether the study file's
    bound, not the vehicle, decides the answer (``optim.core._optimize.beyond_bounds``)."""

    bounds: dict  # label -> [lower, upper] searched
    design: dict  # label -> value found there (SI)
    objective: float  # [N m]
    objective_change_percent: float  # against the baseline design
    on_bound: list  # labels still on a bound (moved or not)
    status: str
    success: bool


@dataclass(frozen=True)
class Optimum(Section):
    """The optimal design: its evaluation, the design and vehicle, and the solver's record."""

    evaluation: Evaluation
    design: dict  # label -> value (SI)
    design_baseline: dict
    vehicle: Vehicle
    solver: OptimizeResult
    objective_spread: float  # relative range of the objective over the bounds (near 0: flat)
    found_by: str | None = None  # the search's run that found it, when not IPOPT from the baseline
    beyond_bounds: BeyondBounds | None = None  # when it sits on a bound: what lies past it
    OPTIONAL = ("found_by", "beyond_bounds")

    @property
    def objective(self) -> float:
        return self.evaluation.objective

    @property
    def status(self) -> str:
        return self.solver.status

    @property
    def iterations(self) -> int:
        return self.solver.iterations

    @property
    def wall_time(self) -> float:
        return self.solver.wall_time

    def to_dict(self) -> dict:
        out = self.evaluation.to_dict()
        rest = super().to_dict()
        del rest["evaluation"]
        return {**out, **rest}

    @classmethod
    def from_dict(cls, d: dict) -> Optimum:
        """Read back from results.json's ``optimum``, where the evaluation's fields sit beside the optimum's own."""
        own = {f.name for f in fields(cls)} - {"evaluation"}
        return super().from_dict({**{k: v for k, v in d.items() if k in own},
                                  "evaluation": {k: v for k, v in d.items() if k not in own}})


@dataclass(frozen=True)
class Scan(Section):
    """The objective along one variable over its bounds, the others held at the optimum."""

    variable: str
    unit: str
    grid: list
    objective: list
    feasible: list | None = None  # per grid point: a steady state at every speed and every constraint met
    OPTIONAL = ("feasible",)


@dataclass(frozen=True)
class FirstTyres(Section):
    """A design's first tyres to wear out (a ``wear`` block): their axle and tread life [km] (None: never)."""

    axle: str
    km: float | None


@dataclass(frozen=True)
class CompareRow(Section):
    """The optimum under one maneuver kind x objective measure, against the baseline."""

    kind: str
    measure: str
    design: dict
    status: str
    objective_spread: float
    objective_baseline: float
    objective: float
    objective_change_percent: float
    axle_wear_baseline: list
    axle_wear: list
    axle_wear_change_percent: list
    understeer_gradient: float
    understeer_gradient_baseline: float
    # each axle's sum under the row's measure (optim.objectives.axle_output names it): the Eq. 11 index, or friction
    # work per axle, per tyre or per kg of tread [its unit]
    axle_measure: str | None = None
    axle_values_baseline: list | None = None
    axle_values: list | None = None
    axle_change_percent: list | None = None
    first_tyres: dict[str, FirstTyres] | None = None  # with a wear block: design (baseline, optimum) -> its first tyres
    OPTIONAL = ("axle_measure", "axle_values_baseline", "axle_values", "axle_change_percent", "first_tyres")


@dataclass(frozen=True)
class ObjectiveSpec(Section):
    """The study's objective as resolved: its ``measure``, the ``axles`` it sums over (names), the
    ``speed_weights``, and per axle the ``tyres`` (the per-tyre measures' divisor) and the usable
    ``tread_mass`` of one tyre [kg] (the per-tread measures')."""

    measure: str
    axles: list[str]
    speed_weights: list[float]
    tyres: list[float]
    tread_mass: list[float]


@dataclass(frozen=True)
class ConstraintRow(Section):
    """One of the problem's constraints: its ``label``, ``kind`` and bounds (its metric's unit; None: open)."""

    label: str
    kind: str
    lower: float | None
    upper: float | None


@dataclass(frozen=True)
class SolveResult(Section):
    """``optim.solve(study)``: the baseline and, with a design block, the optimum and what follows from it."""

    study: str
    description: str
    vehicle: Vehicle
    maneuver: Maneuver
    objective_spec: ObjectiveSpec
    baseline: Evaluation
    optimum: Optimum | None = None
    scan: Scan | None = None
    constraints: list[ConstraintRow] | None = None  # the problem's constraints
    compare: list[CompareRow] | None = None  # per kind x measure
    OPTIONAL = ("optimum", "scan", "constraints", "compare")

    def replace(self, **changes: Any) -> SolveResult:  # noqa: ANN401 - any of its fields
        return replace(self, **changes)


@dataclass(frozen=True)
class StageResult:
    """What one optional stage returns: its results.json section, report section and figures."""

    key: str  # its section name in results.json
    data: object  # the section: a typed result (``to_dict()`` is what results.json holds) or, untyped, a dict
    markdown: str = ""  # a report section (starts with "## ")
    lead: str = ""  # the study's answer when a stage holds it (a route study's duty cycle, tread life): shown first
    figures: dict = field(default_factory=dict)  # file name -> PNG bytes
    headline: bool = False  # the study's point (e.g. a verdict): shown right after the summary
    optimum: Optimum | None = None  # a better optimum than the core's (the search): the pipeline adopts it
    sections: dict = field(default_factory=dict)  # further results.json sections of this stage, by key

    def section(self) -> dict:
        """The section as results.json holds it."""
        return plain(self.data)


@dataclass(frozen=True)
class RunResult:
    """``optim.run(...)``: where the files are and the result objects they were written from."""

    out: Path
    results_json: Path
    report: Path
    figures: dict  # file name -> path
    core: SolveResult
    stages: dict  # key -> StageResult
    results: dict  # what results.json holds

    @property
    def optimum(self) -> Optimum | None:
        return self.core.optimum
