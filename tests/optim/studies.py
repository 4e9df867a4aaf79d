"""Study files for tests: the one helper that writes a study, as text or as a dict, where a test needs a file."""
from __future__ import annotations

from pathlib import Path

import yaml


def write_study(folder: Path, study: str | dict, name: str = "s.yaml") -> Path:
    """``study`` written to ``folder/name``: text as it is (line numbers as the test wrote them), a dict as YAML
    with its keys in their order. Returns the file's path."""
    path = Path(folder) / name
    path.write_text(study if isinstance(study, str) else yaml.safe_dump(study, sort_keys=False))
    return path


def route_duty_problem(folder: Path, study: dict, measure: str, axles: tuple) -> tuple:
    """(study, route block, routes, load cases, duty problem) of a route study written to ``folder``."""
    from optim.pipeline import load_study
    from optim.routes import _duty as duty
    from optim.routes import _loadcases as loadcases
    from optim.routes import build
    from optim.routes._spec import RouteBlockSpec

    loaded = load_study(write_study(folder, study, "study.yaml"))
    block = RouteBlockSpec.model_validate(loaded.spec["route"])
    routes = [build(r, block.profile, folder) for r in block.routes]
    cases, _ = loadcases.resolve(block, loaded.vehicle)
    return loaded, block, routes, cases, duty.build(loaded, routes, cases, block, measure, axles)
