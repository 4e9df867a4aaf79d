"""``python -m optim.run STUDY.yaml [--out DIR]``: run a study and write its results.

The command line is ``optim.cli.run_main`` (also ``tyrewear run``); the library's entry point is
``optim.pipeline.run`` (``from optim import run``). This file only starts the command: nothing imports it.
"""
import os
import sys

from optim.cli import run_main, single_threaded_blas

if __name__ == "__main__":
    single_threaded_blas()  # before numpy is imported (optim.cli imports none of the engine)
    code = run_main()
    # everything is written, published and its worker processes ended: skip the interpreter's teardown of
    # casadi, cvxpy, scipy and optuna (0.3 s of finalizers and freeing, after the run is over)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
