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

import argparse
import importlib
import os
import signal
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from optim.inputs._errors import StudyError

if TYPE_CHECKING:
    from optim.runtime._options import RunOptions

USAGE = __doc__.split("::", 1)[1].split("Each subcommand", 1)[0].strip("\n")

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143  # 128 + SIGTERM
RUN_DESCRIPTION = "``python -m optim.run STUDY.yaml [--out DIR]``: run a study and write its results."


def parse_run_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The flags of ``python -m optim.run`` (and ``tyrewear run``)."""
    ap = argparse.ArgumentParser(prog="python -m optim.run", description=RUN_DESCRIPTION)
    ap.add_argument("study", help="study file (YAML)")
    ap.add_argument("--out", help="output folder (default results/<study>/)")
    ap.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    ap.add_argument("--seed", type=int, help="seed of the search's optuna samplers and multistart (a search with one worker is repeatable)")
    ap.add_argument("--resume", action="store_true",
                    help="continue an interrupted run, keeping its finished work (sweep chunks, search trials; interrupted trials are re-run)")
    ap.add_argument("--storage", metavar="URL", help="optuna storage URL for the search (default: journal file <out>/search/optuna.journal)")
    ap.add_argument("--workers", type=int,
                    help="parallel worker processes (sweeps: default one per core, 0 = in-process; the search: default 1)")
    ap.add_argument("--scheduler", help="Dask scheduler address: run sweep chunks on that cluster")
    ap.add_argument("--no-figures", dest="figures", action="store_false",
                    help="draw no figures (the report then has no image links)")
    ap.add_argument("--force", action="store_true", help="replace a run of another study in --out")
    return ap.parse_args(argv)


def options_of(args: argparse.Namespace) -> RunOptions:
    """The parsed flags as the one typed ``RunOptions``."""
    from optim.runtime._options import RunOptions  # lazy: 20 ms at start-up, which `tyrewear CMD --help` need not pay

    return RunOptions(seed=args.seed, resume=args.resume, workers=args.workers, storage=args.storage,
                      scheduler=args.scheduler, figures=args.figures, force=args.force)


def run_main(argv: list[str] | None = None) -> int:
    """``python -m optim.run STUDY.yaml [--out DIR] ...`` and ``tyrewear run``: run a study through
    ``optim.pipeline.run``, print its answer; exit 2 on bad input (one line per problem), 130 or 143 when
    interrupted or terminated, 1 on an internal error (one line, unless ``--debug``)."""
    args = parse_run_args(argv)
    # lazy: optim.pipeline (the engine) costs 0.8 s at start-up, optim.rundir 0.13 s and the answer 0.26 s,
    # which `tyrewear CMD --help` need not pay
    from optim import rundir
    from optim.pipeline import run
    from optim.reporting._answer import lines
    from optim.runtime._output import NonFiniteOutput

    rundir.install_signal_handlers()
    try:
        done = run(args.study, args.out, options_of(args))
    except StudyError as exc:
        for line in exc.messages:
            print(f"error: {rundir.masked(line, args.storage)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return _interrupted(rundir.signalled())
    except NonFiniteOutput as exc:
        print(f"error: a computed result is not a finite number: {exc.where} = {exc.value}; nothing published "
              "(the study's numbers lead outside what the model can compute)", file=sys.stderr)
        return 1
    except Exception as exc:  # noqa: BLE001 - one line, never a traceback, unless asked
        if rundir.signalled():  # a library turned the KeyboardInterrupt into its own error (casadi does)
            return _interrupted(rundir.signalled())
        full = rundir.disk_full(exc)
        if full is not None:
            print(f"error: no space left on device while writing {rundir.written_file(exc)} "
                  "(nothing published; the previous complete run is as it was)", file=sys.stderr)
            return 1
        if args.debug:
            raise
        print(f"error: internal error: {type(exc).__name__}: {rundir.masked(str(exc), args.storage)} "
              "(rerun with --debug for the traceback)", file=sys.stderr)
        return 1

    for line in lines(done):  # the answer, and what it rests on with the report's path
        print(line)
    return 0


def _interrupted(signum: int | None) -> int:
    what = "terminated (SIGTERM)" if signum == signal.SIGTERM else "interrupted"
    print(f"{what}: nothing published, the previous complete run is as it was (finished sweep chunks and search "
          "trials are kept: rerun with --resume)", file=sys.stderr)
    return EXIT_TERMINATED if signum == signal.SIGTERM else EXIT_INTERRUPTED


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
    "run": run_main,
    "report": _main_of("optim.web.report"),
    "compare": _main_of("optim.compare"),
    "paper": _main_of("optim.paper"),
    "check": check,
}


# The engine runs in parallel by processes (the figure process, the search's trials, worker pools: one per
# core) on matrices of a few rows, so a BLAS thread pool in each process only oversubscribes the cores: numpy,
# scipy and scs each load their own OpenBLAS, whose threads spin at start-up and after every call. In the main
# study they took 0.24 s of the 3.5 s of CPU of its processes (and 0.13 s of its wall time). Dask's nanny sets
# the same for its workers. Effective only before numpy is first imported.
BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def single_threaded_blas() -> None:
    """One BLAS thread per process, in this process and every process it starts, unless the user set a count."""
    for var in BLAS_THREADS:
        os.environ.setdefault(var, "1")


def main(argv: list[str] | None = None) -> int:
    single_threaded_blas()  # the process's own entry point (the tyrewear script), before numpy is imported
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
