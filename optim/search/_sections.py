"""The search's typed results: results.json ``search`` and its parts, named as there (SI units).

Maps that stay maps, because their keys are data: a design (variable label -> value: ``Trial.params``,
``Best.design``, ``Candidate.design``, ``SampledBest.design``) and a solver's own counters
(``IpoptRun.evaluations``, ``IpoptRun.extra``: whatever the local solver reports).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from optim.results import Section
from optim.solvers import ActiveBound, ActiveConstraint


@dataclass(frozen=True)
class Settings(Section):
    """The block's settings as the run used them (``seed``: the command line's, else the block's)."""

    trials: int
    timeout: float | None
    sampler: str
    multistart: int
    spread: str
    polish: int
    seed: int | None
    workers: int


@dataclass(frozen=True)
class TrialCounts(Section):
    """How many optuna trials ended each way (interrupted: FAIL without a reason, re-run on resume)."""

    complete: int
    feasible: int
    infeasible: int
    failed: int
    interrupted: int
    reruns: int
    surplus: int
    running: int
    waiting: int


@dataclass(frozen=True)
class Trial(Section):
    """One optuna trial that finished (COMPLETE) or failed (FAIL)."""

    number: int
    state: str
    params: dict[str, float]  # label -> value (SI)
    value: float | None  # the objective [N m]; no answer unless COMPLETE: nan (null in results.json)
    feasible: bool
    max_violation: float | None
    violated: str | None  # the constraint a COMPLETE trial breaks most (optim.search._worker)
    reason: str | None
    rerun_of: int | None
    worker: str | None


@dataclass(frozen=True)
class IpoptRun(Section):
    """An IPOPT run of the search: ``OptimizeResult.to_dict()`` (``extra``: what a solver adds), its
    feasibility, and for a polish the trial it started from."""

    name: str
    x: list[float]
    fun: float
    status: str
    success: bool
    iterations: int
    wall_time: float
    message: str
    x0: list[float]
    active_bounds: list[ActiveBound]  # as OptimizeResult holds them (optim.solvers)
    active_constraints: list[ActiveConstraint]
    evaluations: dict[str, int]  # the solver's call counters
    feasible: bool
    max_violation: float | None  # None: no answer at the run's design
    extra: dict = field(default_factory=dict)
    trial: int | None = None
    OPTIONAL = ("trial",)


@dataclass(frozen=True)
class Best(Section):
    """The reported optimum: the best feasible IPOPT result."""

    source: str
    design: dict[str, float]
    objective: float
    status: str


@dataclass(frozen=True)
class Candidate(Section):
    """One row of the comparison: an IPOPT result (``local``) or a sampled point (``sampled``)."""

    source: str
    kind: str  # local (IPOPT) or sampled
    design: dict[str, float]
    objective: float
    relative_difference: float  # to the reported optimum
    status: str
    agrees: bool
    note: str


@dataclass(frozen=True)
class Agreement(Section):
    tolerance: float  # relative
    agree: bool
    issues: list[str]
    core_is_best: bool


@dataclass(frozen=True)
class Resume(Section):
    """What resuming found (``optim.search._storage.prepare``) and reclaimed (``storage.reclaim``)."""

    resumed: bool
    stored_trials: int
    journal_bytes_cut: int
    marked_failed: list[int]  # trial numbers left RUNNING by the interrupted run, marked FAIL
    enqueued: list[int]  # interrupted trials enqueued again with their parameters


@dataclass(frozen=True)
class SampledBest(Section):
    """The best feasible point of a grid or sample."""

    design: dict[str, float]
    objective: float  # N m


@dataclass(frozen=True)
class DenseGrid(Section):
    """``optim.search._grid.dense_grid``: the objective on a grid over the bounds (one or two variables)."""

    variables: list[str]
    units: list[str]
    points_per_variable: int
    axes: list[list[float]]
    step: list[float]
    objective: list  # per grid point (nested per variable), nan (null in results.json) without a steady state
    feasible: list  # per grid point, nested as ``objective``
    n_feasible: int
    best: SampledBest | None = None  # the best feasible point, if any
    OPTIONAL = ("best",)


@dataclass(frozen=True)
class DenseSample(Section):
    """``optim.search._grid.dense_sample``: a scrambled Sobol sample of the bounds (three or more variables)."""

    variables: list[str]
    points: int
    n_feasible: int
    best: SampledBest | None = None
    OPTIONAL = ("best",)


@dataclass(frozen=True)
class SearchSection(Section):
    """results.json ``search``: the trials, the IPOPT runs, the grid (or sample), and how they agree."""

    settings: Settings
    storage: str
    resume: Resume
    trial_counts: TrialCounts
    search_time: float  # s
    ipopt_time: float  # s
    trials: list[Trial]
    multistart: list[IpoptRun]
    polish: list[IpoptRun]
    grid: DenseGrid | None  # for one or two variables
    sample: DenseSample | None  # else
    best: Best
    candidates: list[Candidate]
    agreement: Agreement
