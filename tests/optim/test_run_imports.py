"""What a run's own process imports: the engine and (when they run) the stage modules, but neither matplotlib
(figures are drawn in the figure process, which imports it) nor scipy.stats (Sobol' points come from
``optim.core._sobol``): each costs 0.4-1.5 s of start-up CPU."""
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

CODE = """
import sys
import optim.cli, optim.pipeline
from optim.pipeline import STAGES
assert STAGES and all(stage.module for stage in STAGES)
print(sorted(m for m in ("matplotlib", "scipy.stats") if m in sys.modules))

import numpy as np
from optim.core._optimize import objective_spread
from optim.pipeline import load_study
from optim.problem import build_problem
from optim.routes._lock import screening_designs
from optim.search._multistart import spread
objective_spread(build_problem(load_study("studies/light_commercial_vehicle.yaml")))
spread(np.zeros(3), np.ones(3), 11, seed=0)
screening_designs(np.zeros(12), np.ones(12), np.full(12, 0.5))
print(sorted(m for m in ("matplotlib", "scipy.stats") if m in sys.modules))
"""


def test_a_run_imports_neither_matplotlib_nor_scipy_stats_up_front_nor_for_its_sobol_points():
    proc = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, cwd=ROOT,
                          env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["[]", "[]"]
