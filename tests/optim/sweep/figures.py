"""The whole-run sweep tests' figures: the sweep's own drawn, the others skipped."""
from contextlib import contextmanager

import pytest


@contextmanager
def sweep_figures_only():
    """Runs inside draw the sweep's figures (``optim.sweep._plots``) as usual, in the run's figure process, and
    skip the others as ``--no-figures`` skips each figure: these tests check the sweep's figures, and the
    core's are checked in tests/optim/reporting/."""
    from optim.reporting._figures import SKIPPED, Renderer

    real = Renderer.submit

    def submit(self, module, qualname, args, kwargs):
        return real(self, module, qualname, args, kwargs) if module == "optim.sweep._plots" else SKIPPED

    mp = pytest.MonkeyPatch()
    mp.setattr(Renderer, "submit", submit)
    try:
        yield
    finally:
        mp.undo()
