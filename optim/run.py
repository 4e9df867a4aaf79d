"""``python -m optim.run STUDY.yaml [--out DIR]``: run a study and write its results.

Flow: study file -> ``optim.pipeline.load_study`` (validated Study, every block) ->
``optim.pipeline.run`` (core, stages in dependency order) -> files in DIR (default
``results/<study>/``), through the run's staging folder (``optim.rundir``): bad input writes
nothing, and a crash, kill or full disk leaves the previous complete run as it was. The
library's entry point is the same ``run``
(``from optim import run``); this module adds the command line.
"""
from __future__ import annotations

import argparse
import os
import signal
import sys
import types

from optim import rundir
from optim._answer import lines
from optim._errors import StudyError
from optim._options import RunOptions
from optim._output import NonFiniteOutput
from optim.pipeline import run

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143  # 128 + SIGTERM


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="python -m optim.run", description=__doc__.splitlines()[0])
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
    return RunOptions(seed=args.seed, resume=args.resume, workers=args.workers, storage=args.storage,
                      scheduler=args.scheduler, figures=args.figures, force=args.force)


def main(argv: list[str] | None = None) -> int:

    args = parse_args(argv)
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


class _Module(types.ModuleType):
    """``from optim import run`` may find this module (``optim.run``) rather than the function:
    calling it calls the function, so both spellings work."""

    __call__ = staticmethod(run)  # optim.pipeline.run itself, its signature and all


sys.modules[__name__].__class__ = _Module

if __name__ == "__main__":
    code = main()
    # everything is written, published and its worker processes ended: skip the interpreter's teardown of
    # casadi, cvxpy, scipy and optuna (0.3 s of finalizers and freeing, after the run is over)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
