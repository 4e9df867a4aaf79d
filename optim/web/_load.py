"""Read a run folder for the web pages: results.json (complete, of this version) and report.md."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TypeGuard

from optim.inputs._errors import StudyError

# fields the pages read; a results.json without one was written by an older version
REQUIRED = (
    "study", "vehicle.axles", "maneuver.kind", "maneuver.speeds", "objective_spec.measure",
    "baseline.wear", "baseline.axle_wear", "baseline.objective", "baseline.handling", "provenance",
)
STATUS_FILES = ("manifest.json", "run.json")  # a run manifest, where the run writes one: its status must say complete


@dataclass
class Run:
    folder: Path
    results: dict
    markdown: str  # report.md
    resolved: dict | None  # study_resolved.json, where present


def _get(d: dict, dotted: str) -> object:
    for key in dotted.split("."):
        if not isinstance(d, dict) or key not in d:
            return None
        d = d[key]
    return d


def missing_fields(results: dict) -> list[str]:
    return [f for f in REQUIRED if _get(results, f) is None]


def _numbers(v: object) -> TypeGuard[list[float]]:
    return isinstance(v, list) and bool(v) and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)


def wrong_fields(results: dict) -> list[str]:
    """Fields every page reads whose shape is not this version's: 'dotted.key (what it should be)'."""
    axles_read, speeds_read = _get(results, "vehicle.axles"), _get(results, "maneuver.speeds")
    out = []
    axles: list | None = None
    speeds: list[float] | None = None
    if isinstance(axles_read, list) and axles_read and all(isinstance(a, dict) and isinstance(a.get("name"), str) for a in axles_read):
        axles = axles_read
    else:
        out.append("vehicle.axles (a list of axles with names)")
    if _numbers(speeds_read):
        speeds = speeds_read
    else:
        out.append("maneuver.speeds (a list of speeds)")
    for case in ("baseline", "optimum"):
        block = results.get(case)
        if case == "optimum" and block is None:
            continue
        if not isinstance(block, dict):
            out.append(f"{case} (an object)")
            continue
        wear, axle_wear = block.get("wear"), block.get("axle_wear")
        if not (isinstance(wear, list) and all(_numbers(row) for row in wear)
                and (speeds is None or len(wear) == len(speeds))
                and (axles is None or all(len(row) == len(axles) for row in wear))):
            out.append(f"{case}.wear (speeds x axles numbers)")
        if not (_numbers(axle_wear) and (axles is None or len(axle_wear) == len(axles))):
            out.append(f"{case}.axle_wear (a number per axle)")
    return out


def _status(folder: Path) -> str | None:
    for name in STATUS_FILES:
        path = folder / name
        if path.is_file():
            try:
                status = json.loads(path.read_text()).get("status")
            except (OSError, ValueError, AttributeError):
                return f"unreadable {name}"
            if status is not None:
                return str(status)
    return None


def load_run(folder: Path | str, results: dict | None = None) -> Run:
    """The run in ``folder``; ``results`` (the run's in-memory results) instead of its results.json.

    Raises StudyError with one line: not a run folder, an incomplete run, a run of an older version."""
    folder = Path(folder)
    if not folder.is_dir():
        raise StudyError(f"{folder}: not a run folder (no such folder)")
    if results is None:
        status = _status(folder)
        if status is not None and status != "complete":
            raise StudyError(f"{folder}: the run is not complete (status {status}); rerun it, or --resume it")
        path = folder / "results.json"
        if not path.is_file():
            raise StudyError(f"{folder}: no results.json: not a run folder, or the run did not complete")
        try:
            results = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise StudyError(f"{path}: unreadable results.json ({type(exc).__name__}): an incomplete run?") from None
        if not isinstance(results, dict):
            raise StudyError(f"{path}: results.json does not hold a results object")
    missing = missing_fields(results)
    if missing:
        raise StudyError(f"{folder / 'results.json'}: written by an older version of the engine: missing fields "
                         + ", ".join(missing) + " (rerun the study)")
    wrong = wrong_fields(results)
    if wrong:
        raise StudyError(f"{folder / 'results.json'}: not a results.json of this version: wrong "
                         + ", ".join(wrong) + " (rerun the study)")
    md = folder / "report.md"
    if not md.is_file():
        raise StudyError(f"{folder}: no report.md: the run did not complete")
    resolved = None
    if (folder / "study_resolved.json").is_file():
        try:
            resolved = json.loads((folder / "study_resolved.json").read_text())
        except (OSError, ValueError):
            resolved = None
    return Run(folder, results, md.read_text(), resolved)
