"""The stages of a run, in one registry: what a study may ask for beyond its core, and how it runs.

A stage follows the ``Stage`` protocol. The registry ``STAGES`` holds every stage the engine runs,
and from it come:

- the study schema's optional blocks (``Registry.study_schema``: the core's ``optim.schema.CoreSpec``
  with one optional block per stage that has one);
- the run's order (``optim.pipeline``): the stages that may find a better optimum first, then the
  others in the order they were registered, those with static figures computed first;
- each stage's interactive figures in report.html (``Registry.web_figures``), beside the core's;
- the report's sections (a stage's ``StageResult.markdown``, in the registry's order);
- the keys a resume may change (``Registry.resumable``, ``optim.runtime._fingerprint``).

Adding a stage means writing its module (or package) and registering it: a line in ``_BUILTIN``
below for the engine's own, or ``STAGES.register(stage)`` for one of your own before the study is
loaded. ``STAGES.describe()`` lists what is registered.

The engine's stages are registered by name (``ModuleStage("optim.stages._<key>", described=...)``):
what the registry needs before a stage runs (its key, block, section, resumable keys and web
figures) is described here by the names of its objects, and the stage's module, with its engine,
figures and web code, is imported only when the stage checks its block, applies or runs. So
importing the registry (every run, every spawned worker that unpickles a study) costs the blocks'
pydantic models alone.
"""
from __future__ import annotations

import contextlib
import importlib
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from types import ModuleType
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from pydantic import BaseModel, create_model

from optim.runtime._fingerprint import CORE, CORE_RESUMABLE, SOLVER_RESUMABLE
from optim.schema import CoreSpec

if TYPE_CHECKING:
    from pathlib import Path

    from optim.results import SolveResult, StageResult
    from optim.runtime._caches import Caches
    from optim.runtime._options import RunOptions
    from optim.stages import RunContext
    from optim.study import Study

WebFigure = Callable  # (results.json as a dict, the run folder) -> [plotly Figure]


@runtime_checkable
class Stage(Protocol):
    """One optional stage of a study run, after the core (baseline, IPOPT optimum)."""

    @property
    def key(self) -> str:
        """Its block's key in the study and its section in results.json."""

    @property
    def block(self) -> type[BaseModel] | None:
        """Its block's pydantic model; None: it runs without a block (tyres)."""

    @property
    def section(self) -> type:
        """Its typed result (``optim.results.Section``): ``to_dict()`` is the results.json section."""

    @property
    def resumable(self) -> tuple[str, ...]:
        """Keys of its block a resume may change (they do not change stored work)."""

    @property
    def finds_optimum(self) -> bool:
        """May it return a better optimum? It then runs before what depends on the optimum."""

    @property
    def static_figures(self) -> bool:
        """Are its figures images in report.html too (no interactive twin), which the page waits for? It is then
        computed before the others (``optim.pipeline``)."""

    @property
    def web_figures(self) -> Mapping[str, WebFigure]:
        """Report PNG name -> its interactive figure in report.html."""

    def applies(self, study: Study) -> bool:
        """Does the study ask for it?"""

    def check(self, study: Study) -> list:
        """Semantic checks of its block against the validated Study: [(dotted location, message)]."""

    def start(self, study: Study, out: Path, options: RunOptions, caches: Caches) -> object | None:
        """Work begun ahead of the core (forked), collected by ``run``; None where there is none.
        The object returned has ``stop()`` (the run failed before the stage collected it). ``caches``:
        the run's problems and solvers (``optim.runtime._caches``), as ``RunContext.caches`` later."""

    def run(self, study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
        """Its result (``StageResult``, data its ``section``) from the study and the core's typed results."""


def imported(name: str) -> ModuleType:
    """The module ``name``, imported on first use."""
    # imported here, by name, for start-up time: the stages' modules with their engines, figures and web code
    # (optuna, plotly) cost 0.35-0.45 s of the CPU of ``import optim.run`` (1.05-1.15 s with them, 0.68-0.71 s without;
    # python -X importtime), paid by every process that imports the registry, spawned workers included
    return importlib.import_module(name)


def resolve(ref: str) -> Any:  # noqa: ANN401 - a class or a function, named by its module
    """The object ``"package.module:name"`` names, its module imported on first use."""
    module, _, name = ref.partition(":")
    return getattr(imported(module), name)


@dataclass(frozen=True)
class Described:
    """What the registry knows of a stage before its module is imported: its key, its block (the
    schema needs it; blocks are pydantic models in light modules, ``_spec``), its typed section and
    the keys of its block a resume may change. ``block`` and ``section`` name an object as
    ``"package.module:Name"``; ``tests/optim/test_stage_registry.py`` checks them against the module's own."""

    key: str
    block: str | None
    section: str
    resumable: tuple[str, ...] = ()


@dataclass(frozen=True)
class LazyFigure:
    """An interactive figure's builder named ``"package.module:name"``, imported when the figure is drawn
    (plotly and the stage's web code load in the process that draws report.html). ``args``: the builder
    is ``name(*args)``, one of a family of figures made by one function."""

    ref: str
    args: tuple = ()

    def __call__(self, *args: object, **kwargs: object) -> Any:  # noqa: ANN401 - what the builder returns
        build = resolve(self.ref)
        return (build(*self.args) if self.args else build)(*args, **kwargs)


@dataclass(frozen=True)
class ModuleStage:
    """A stage written as a module: ``KEY``, ``BLOCK``, ``SECTION``, ``applies``, ``check``, ``run``, and
    optionally ``RESUMABLE`` and ``start``.

    ``source``: the module, or its dotted name with ``described`` (``Described``): then the module, its
    engine and figures are imported only when the stage checks its block, applies or runs; a stage with
    a block does not apply, and imports nothing, while the study has no such block."""

    source: ModuleType | str
    finds_optimum: bool = False
    static_figures: bool = False
    web_figures: Mapping[str, WebFigure] = field(default_factory=dict)
    described: Described | None = None

    def __post_init__(self) -> None:
        if isinstance(self.source, str) and self.described is None:
            raise TypeError(f"stage module {self.source!r} named without its description (optim.stages.registry.Described)")

    @property
    def module(self) -> ModuleType:
        if isinstance(self.source, str):
            return imported(self.source)
        return self.source

    @property
    def key(self) -> str:
        return self.described.key if self.described is not None else self.module.KEY

    @property
    def block(self) -> type[BaseModel] | None:
        if self.described is None:
            return self.module.BLOCK
        return resolve(self.described.block) if self.described.block is not None else None

    @property
    def section(self) -> type:
        return resolve(self.described.section) if self.described is not None else self.module.SECTION

    @property
    def resumable(self) -> tuple[str, ...]:
        if self.described is not None:
            return self.described.resumable
        return tuple(getattr(self.module, "RESUMABLE", ()))

    def applies(self, study: Study) -> bool:
        if self.described is not None and self.described.block is not None and study.block(self.key) is None:
            return False  # without its block, no stage of the engine applies: its module stays unimported
        return self.module.applies(study)

    def check(self, study: Study) -> list:
        return self.module.check(study)

    def start(self, study: Study, out: Path, options: RunOptions, caches: Caches) -> object | None:
        begin = getattr(self.module, "start", None)
        return begin(study, out, options, caches=caches) if begin is not None else None

    def run(self, study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
        return self.module.run(study, core, ctx)


def _has(stage: object, name: str) -> bool:
    """Has ``stage`` the attribute ``name``, without computing it (a described stage's section imports its module)?"""
    return hasattr(type(stage), name) or name in getattr(stage, "__dict__", {})


class Registry:
    """Stages by key, in registration order."""

    def __init__(self, stages: Iterable[Stage] = ()) -> None:
        self._stages: dict[str, Stage] = {}
        self._schemas: dict[tuple, type[BaseModel]] = {}  # by blocks: the same blocks, the same class
        for stage in stages:
            self.register(stage)

    def register(self, stage: Stage) -> Stage:
        missing = [name for name in ("key", "block", "section", "resumable", "finds_optimum", "static_figures",
                                     "web_figures", "applies", "check", "start", "run") if not _has(stage, name)]
        if missing:
            raise TypeError(f"stage {getattr(stage, 'key', stage)!r} lacks {', '.join(missing)} (optim.stages.registry.Stage)")
        if stage.key in self._stages or stage.key in CoreSpec.model_fields:
            raise ValueError(f"a stage or core block '{stage.key}' is registered already")
        if stage.block is not None and not set(stage.resumable) <= set(stage.block.model_fields):
            raise ValueError(f"stage '{stage.key}': resumable keys {sorted(set(stage.resumable) - set(stage.block.model_fields))} "
                             "are not keys of its block")
        self._stages[stage.key] = stage
        return stage

    def unregister(self, key: str) -> Stage:
        return self._stages.pop(key)

    @contextlib.contextmanager
    def registered(self, stage: Stage) -> Iterator[Stage]:
        """``with STAGES.registered(stage):`` the stage is there inside the block only."""
        self.register(stage)
        try:
            yield stage
        finally:
            self.unregister(stage.key)

    def __getitem__(self, key: str) -> Stage:
        return self._stages[key]

    def __contains__(self, key: str) -> bool:
        return key in self._stages

    def __iter__(self) -> Iterator[Stage]:
        """In run order: the stages that may find a better optimum, then the others as registered."""
        stages = list(self._stages.values())
        return iter([s for s in stages if s.finds_optimum] + [s for s in stages if not s.finds_optimum])

    def __len__(self) -> int:
        return len(self._stages)

    def keys(self) -> list[str]:
        return [s.key for s in self]

    def blocks(self) -> dict[str, type[BaseModel]]:
        """Block key -> its pydantic model, for the stages that have a block."""
        return {s.key: s.block for s in self._stages.values() if s.block is not None}

    def study_schema(self) -> type[BaseModel]:
        """The study file's schema: the core (``CoreSpec``) and each stage's optional block.

        The engine's (``StudySpec`` below) pickles by name, as a validated ``Study`` sent to a worker
        process must."""
        blocks = self.blocks()
        key = tuple(blocks.items())
        if key not in self._schemas:
            fields: dict[str, Any] = {name: (block | None, None) for name, block in blocks.items()}
            self._schemas[key] = create_model("StudySpec", __base__=CoreSpec, __module__=__name__, **fields)
        return self._schemas[key]

    def resumable(self) -> dict[str, tuple[str, ...]]:
        """Block -> the keys a resume may change: the study's own (key ``""``) and each stage's."""
        return {CORE: CORE_RESUMABLE, "solver": SOLVER_RESUMABLE,
                **{s.key: s.resumable for s in self._stages.values() if s.resumable}}

    def web_figures(self) -> dict[str, WebFigure]:
        """Report PNG name -> builder of its interactive figure: the core's, then each stage's."""
        out: dict[str, WebFigure] = dict(CORE_WEB_FIGURES)
        for s in self._stages.values():
            out.update(s.web_figures)
        return out

    def describe(self) -> str:
        """One line per stage, in run order: key, block, what it does to the run."""
        lines = []
        for s in self:
            block = s.block.__name__ if s.block is not None else "no block (runs when it applies)"
            what = [w for w, on in (("may find a better optimum", s.finds_optimum), ("static figures", s.static_figures)) if on]
            lines.append(f"{s.key}: {block}; resumable: {', '.join(s.resumable) or 'nothing'}"
                         + (f"; {', '.join(what)}" if what else "") + (f"; web figures: {', '.join(s.web_figures)}" if s.web_figures else ""))
        return "\n".join(lines)


# the core's interactive figures (``optim.web._figures.CORE_FIGURES``), named: plotly loads in the process that draws them
CORE_WEB_FIGURES = {"wear_vs_speed.png": LazyFigure("optim.web._figures:wear_vs_speed"),
                    "roll_load_transfer.png": LazyFigure("optim.web._figures:roll_load_transfer"),
                    "objective_scan.png": LazyFigure("optim.web._figures:objective_scan")}
_VARIANT_FIGURES = {f"variants_{kind}{tail}.png": LazyFigure("optim.analyses.variants._web:variants_figure", (kind, absolute))
                    for kind in ("step_steer", "fixed_path") for tail, absolute in (("", False), ("_absolute", True))}
# the stages by their module's name, imported when one checks its block, applies or runs; what the registry needs
# before that (key, block, section, resumable keys, figures) is described here, the objects named in full (so the
# import graph's test sees them); tests/optim/test_stage_registry.py checks the descriptions against the modules
_BUILTIN = (
    ModuleStage("optim.stages._search", finds_optimum=True, web_figures={"search.png": LazyFigure("optim.search._web:history")},
                described=Described("search", "optim.search._spec:SearchSpec", "optim.search._sections:SearchSection",
                                    ("trials", "timeout", "multistart", "polish"))),
    ModuleStage("optim.stages._sweep",
                web_figures={"sweep_heat_maps.png": LazyFigure("optim.sweep._web:sweep_heat_maps")},  # returns (figures, control data)
                described=Described("sweep", "optim.sweep._spec:SweepSpec", "optim.sweep._sections:SweepSection",
                                    ("best", "backend", "timeout_s"))),
    ModuleStage("optim.stages._sensitivity",
                web_figures={"sensitivity_tornado.png": LazyFigure("optim.analyses.sensitivity._web:tornado"),
                             "sensitivity_sobol.png": LazyFigure("optim.analyses.sensitivity._web:sobol"),
                             "sensitivity_one_at_a_time.png": LazyFigure("optim.analyses.sensitivity._web:one_at_a_time")},
                described=Described("sensitivity", "optim.analyses.sensitivity._spec:SensitivitySpec",
                                    "optim.analyses.sensitivity._stage:SensitivitySection", ("timeout_s",))),
    ModuleStage("optim.stages._bound", web_figures={"bound_steer_relation.png": LazyFigure("optim.analyses.bound._web:bound_relation")},
                described=Described("bound", "optim.analyses.bound._spec:BoundSpec", "optim.analyses.bound._sections:BoundSection",
                                    ("timeout_s",))),
    ModuleStage("optim.stages._pareto", web_figures={"pareto_front.png": LazyFigure("optim.analyses.pareto._web:pareto_front")},
                described=Described("pareto", "optim.analyses.pareto._spec:ParetoSpec", "optim.analyses.pareto._sections:ParetoSection")),
    ModuleStage("optim.stages._variants",
                web_figures={"variants_change.png": LazyFigure("optim.analyses.variants._web:variants_change"),
                             "variants_sensitivity.png": LazyFigure("optim.analyses.variants._web:variants_sensitivity"),
                             **_VARIANT_FIGURES},
                described=Described("variants", "optim.analyses.variants._spec:VariantsSpec",
                                    "optim.analyses.variants._stage:VariantsSection")),
    ModuleStage("optim.stages._transient", web_figures={"transient.png": LazyFigure("optim.analyses.transient._web:transient")},
                described=Described("transient", "optim.analyses.transient._spec:TransientSpec",
                                    "optim.analyses.transient._sections:TransientSection")),
    ModuleStage("optim.stages._route", described=Described("route", "optim.routes._spec:RouteBlockSpec", "optim.routes._sections:RouteEntry")),
    ModuleStage("optim.stages._tyres", static_figures=True,  # its figures are images in report.html too: the page waits for them
                described=Described("tyres", None, "optim.analyses.tyres._sections:TyresSection")),
    ModuleStage("optim.stages._turning_circle",
                described=Described("turning_circle", None, "optim.analyses.turning_circle._sections:TurningCircleResult")),
    ModuleStage("optim.stages._wear", described=Described("wear", "optim.analyses.wear._spec:WearSpec", "optim.analyses.wear._sections:WearLife")),
    ModuleStage("optim.stages._abrasion_validation", static_figures=True,  # measured against predicted: an image in report.html
                described=Described("abrasion_validation", "optim.analyses.abrasion_validation._spec:AbrasionValidationSpec",
                                    "optim.analyses.abrasion_validation._sections:ValidationSection")),
)
STAGES = Registry(_BUILTIN)
StudySpec = STAGES.study_schema()  # the study file's schema with the engine's stages
