"""Optional stages of a study run, after the core (baseline, IPOPT optimum).

A stage follows ``optim.stages.registry.Stage``; one written as a module defines::

    KEY: str                                   # its block's key in the study and its section in results.json
    BLOCK: type | None                         # its block's pydantic model, in its feature's home; None: no block
    SECTION: type                              # its typed result (optim.results.Section): to_dict() is the
                                               #   results.json section, from_dict() reads it back
    RESUMABLE: tuple[str, ...]                 # optional: keys of its block a resume may change
    def applies(study) -> bool                 # does the study ask for it?
    def check(study) -> list                   # semantic checks of its block against the validated Study:
                                               #   [(dotted location, message)]
    def start(study, out, options, caches)     # optional: work begun ahead of the core (the search's trials)
    def run(study, core, ctx) -> StageResult   # core: optim.results.SolveResult; ctx: RunContext

A stage reads its typed block (``study.block(KEY)``) and the core's typed results, and returns an
``optim.results.StageResult`` whose ``data`` is its ``SECTION``; it never changes what it is given.
Adding a stage means adding its module (or package) and registering it in ``optim.stages.registry``
(``ModuleStage(module, ...)`` in its list of the engine's stages, or ``STAGES.register`` from outside):
the registry gives the study schema its block, the run its place in the order (a stage that may
return a better optimum, the search, runs before what depends on the optimum), report.html its
interactive figures and a resume its resumable keys.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path

from optim.results import Section, StageResult
from optim.runtime._caches import Caches
from optim.runtime._options import RunOptions

__all__ = ["RunContext", "StageResult", "section_type"]


def section_type(key: str) -> type[Section]:
    """The typed result of the stage whose results.json section is ``key`` (imports only that stage)."""
    return importlib.import_module(f"optim.stages._{key}").SECTION


@dataclass(frozen=True)
class RunContext:
    out: Path  # the run folder (a stage writes only below it)
    options: RunOptions = field(default_factory=RunOptions)
    started: dict = field(default_factory=dict)  # key -> what a stage started ahead of the core (optim.pipeline.start)
    caches: Caches = field(default_factory=Caches)  # the run's problems and solvers (optim.runtime._caches): a stage builds on them
