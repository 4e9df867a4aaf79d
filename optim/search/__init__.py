"""Global search around the IPOPT optimum: optuna trials, IPOPT multistart and polish.

Modules, one job each:

- ``_samplers``: sampler name -> optuna sampler (``tpe``, ``cmaes``, ``random``, ``grid``)
- ``_storage``: where trials live (journal file by default, any optuna URL), fresh start
  and the reclaim of trials an interrupted run left unfinished
- ``_evaluate``: one design -> objective, constraint violations or the reason it has no answer
- ``_worker``: one optuna worker (a process) running trials until the study has its count
- ``_multistart``: IPOPT from starts spread over the bounds, in worker processes
- ``_grid``: the dense grid of the objective for one- and two-variable studies
- ``_trials``: the storage made ready, the trials run (forked beside the core, here or in workers)
  and read back as typed rows and counts
- ``_compare``: the reported optimum and how every other result compares with it
- ``_engine``: the trials, the IPOPT runs and the grid (or sample) into one typed section
- ``_sections``: the typed results (results.json ``search``)
- ``_report``: its report.md text; ``_plots``: its PNG (trial history and grid); ``_web``: its
  interactive figures in report.html
- ``_stage``: the stage (block ``search``, ``optim.search._spec.SearchSpec``), a thin adapter in front
  of the engine; ``optim.stages._search`` registers it
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from optim.search._samplers import availability

if TYPE_CHECKING:
    from optim.schema import CoreSpec
    from optim.search._spec import SearchSpec
from optim.search._samplers import SAMPLERS

__all__ = ["SAMPLERS", "availability", "validate"]


def validate(spec: CoreSpec | None) -> list[tuple[tuple, str]]:
    """Semantic checks of the ``search`` block: (dotted location, message) pairs."""
    # the block is a field of the registry's StudySpec, the subclass of CoreSpec made from the stages' blocks
    search: SearchSpec | None = getattr(spec, "search", None)
    if spec is None or search is None:
        return []
    errors: list[tuple[tuple, str]] = []
    if spec.design is None:

        errors.append((("search",), "search needs a design block (variables to search over)"))

    problem = availability(search.sampler)
    if problem:
        errors.append((("search", "sampler"), problem))
    return errors
