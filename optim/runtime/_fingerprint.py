"""One fingerprint of a run: what its results and stored work (sweep chunks, search trials) were computed from.

Built from the validated ``Study``: the resolved vehicle and maneuver (SI, so a preset and its
numbers spelt out agree), the objective, the design variables and constraints, the solver
settings and every optional block. Left out: the study's name and description, and the keys each
stage declares resumable (``Stage.resumable``, gathered into ``Study.resumable`` when the study is
loaded): they say how much to do or show rather than what is computed, so that a resume may extend
a run. The run folder (``optim.rundir``), the search's journal (``optim.search._storage``) and the
sweep's chunks (``optim.sweep._store``) all compare this one fingerprint; the run folder adds the
seed (``run_fingerprint``), and the sweep's chunks their column layout.
"""
from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import asdict
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from optim.study import Study

CORE = ""  # the key of the study's own top-level settings in ``Study.resumable``
CORE_RESUMABLE = ("description", "workers_beyond_cores")  # top-level keys a resume may change
SOLVER_RESUMABLE = ("timeout_s",)  # keys of the solver block a resume may change (a time limit, not what is solved)
NOT_BLOCKS = {"study", "description", "vehicle", "maneuver", "design", "objective"}  # resolved below instead


def digest(obj: object) -> str:
    """sha256 of ``obj`` as canonical JSON (sorted keys)."""
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()


def fingerprint_data(study: Study, resumable: Mapping[str, tuple[str, ...]] | None = None) -> dict:
    """The inputs the fingerprint hashes (plain JSON); ``resumable``: block -> keys left out
    (default: the study's own, ``Study.resumable``)."""
    resumable = getattr(study, "resumable", {}) if resumable is None else resumable
    config = study.config.model_dump(mode="json") if study.config is not None else {}
    blocks = {k: v for k, v in config.items() if k not in NOT_BLOCKS and v is not None}
    for block, keys in resumable.items():
        if block != CORE and isinstance(blocks.get(block), dict):
            blocks[block] = {k: v for k, v in blocks[block].items() if k not in keys}
    return {
        "vehicle": study.vehicle.to_dict(),
        "maneuver": study.maneuver.to_dict(),
        "objective": asdict(study.objective),
        "variables": [asdict(v) for v in study.variables],
        "constraints": [asdict(c) for c in study.constraints],
        "blocks": blocks,
    }


def fingerprint(study: Study) -> str:
    """What the stored work of a run was computed from (the search's trials, the sweep's chunks)."""
    return digest(fingerprint_data(study))


def run_fingerprint(study: Study, seed: int | None) -> str:
    """What a run's results depend on: the study's fingerprint and the seed (not workers, not paths)."""
    return digest({"study": fingerprint(study), "seed": seed})
