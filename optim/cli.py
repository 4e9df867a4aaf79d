"""``tyrewear``: the engine's command line, one command with a subcommand per task.

::

    tyrewear run STUDY.yaml [--out DIR] [--seed N] [--resume] ...   run a study (as python -m optim.run)
    tyrewear report RUN_DIR                                        rebuild the run folder's report.html
    tyrewear compare RUN_DIR... [--out FILE]                       one web page putting runs side by side
    tyrewear paper [--studies DIR] [--out DIR]                     the seed paper's studies and their summary
    tyrewear check PATH...                                         a study file: is it valid? a run folder: complete?

Each subcommand takes the options of its module (``tyrewear run --help``). ``check`` validates a study
file as a run would (one line per problem, exit 2) without computing anything, and checks that a run
folder holds a complete run (``python -m optim.rundir``: exit 0 only then, else 1).
"""
from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from pathlib import Path

from optim._errors import StudyError

USAGE = __doc__.split("::", 1)[1].split("Each subcommand", 1)[0].strip("\n")


def check(argv: list[str]) -> int:
    """``tyrewear check PATH...``: 0 when every study file is valid and every run folder complete; else 2
    (a bad study) or 1 (an incomplete run)."""
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: tyrewear check PATH...\n  a study file (YAML): validate it; a run folder: is it a complete run?")
        return 0 if argv else 2
    from optim import rundir  # lazy: optim.rundir costs 57 ms at start-up, which `tyrewear CMD --help` need not pay

    code = 0
    for path in argv:
        if Path(path).is_dir():
            code = max(code, rundir.main([path]))
            continue
        from pydantic import BaseModel  # lazy: pydantic costs 55 ms at start-up (see rundir above)

        from optim.pipeline import load_study  # lazy: optim.pipeline (the engine) costs 0.8 s at start-up

        try:
            study = load_study(path)
        except StudyError as exc:
            for line in exc.messages:
                print(f"error: {line}", file=sys.stderr)
            code = 2
            continue
        # the blocks only: a study's scalar keys (its name, description, workers_beyond_cores) are no blocks
        blocks = [key for key in study.spec if isinstance(study.block(key), BaseModel)]
        print(f"{path}: valid study '{study.name}' ({', '.join(blocks)})")
    return code


def _main_of(module: str) -> Callable[[list[str]], int]:
    """``module.main``, imported when its command runs: ``tyrewear --help`` or a mistyped command answers
    without loading the engine (about a second)."""
    return lambda argv: importlib.import_module(module).main(argv)


COMMANDS = {
    "run": _main_of("optim.run"),
    "report": _main_of("optim.web.report"),
    "compare": _main_of("optim.compare"),
    "paper": _main_of("optim.paper"),
    "check": check,
}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(f"usage: tyrewear COMMAND [ARGS]\n\n{USAGE}")
        return 0 if argv else 2
    command, rest = argv[0], argv[1:]
    if command not in COMMANDS:
        print(f"error: unknown command '{command}' (commands: {', '.join(COMMANDS)})", file=sys.stderr)
        return 2
    return COMMANDS[command](rest)


if __name__ == "__main__":
    sys.exit(main())
