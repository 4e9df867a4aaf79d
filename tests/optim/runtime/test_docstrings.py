"""scipy imported without its docstring notes (the run's process): the same functions and numbers, the
docstrings as written; once scipy is loaded, nothing is changed."""
import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}

# logsumexp's docstring gets scipy's array-API note when scipy.special is imported; linalg.solve and
# optimize.minimize_scalar are the kinds of function the engine's dependencies call
SCRIPT = textwrap.dedent("""
    import json, sys
    from optim.runtime._docstrings import without_notes
    done = without_notes() if sys.argv[1] == "lean" else None
    import numpy as np
    import scipy.linalg, scipy.optimize, scipy.special
    again = without_notes()
    values = [scipy.special.logsumexp([1.0, 2.0, 3.0]),
              *scipy.linalg.solve([[4.0, 1.0], [2.0, 3.0]], [1.0, 2.0]),
              scipy.optimize.minimize_scalar(lambda x: (x - 0.3) ** 2 + 1.0, bounds=(0.0, 1.0), method="bounded").x]
    print(json.dumps({"done": done, "again": again, "values": [float(v) for v in values],
                      "note": "Array API Standard Support" in scipy.special.logsumexp.__doc__,
                      "doc": scipy.special.logsumexp.__doc__.split(chr(10))[0]}))
""")


def _run(mode: str) -> dict:
    import json

    proc = subprocess.run([sys.executable, "-c", SCRIPT, mode], capture_output=True, text=True, cwd=ROOT, env=ENV,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_scipy_without_notes_computes_the_same_and_keeps_the_docstrings_as_written():
    lean, plain = _run("lean"), _run("plain")
    assert lean["done"] is True and lean["again"] is False and plain["again"] is False
    assert lean["values"] == plain["values"]  # the same functions, bit for bit
    # closed forms: log(e + e^2 + e^3), the 2x2 system by Cramer's rule, the parabola's vertex
    import math

    assert math.isclose(lean["values"][0], math.log(math.e + math.e ** 2 + math.e ** 3), rel_tol=1e-15)
    assert math.isclose(lean["values"][1], (1 * 3 - 1 * 2) / 10, rel_tol=1e-14)
    assert math.isclose(lean["values"][2], (4 * 2 - 2 * 1) / 10, rel_tol=1e-14)
    assert abs(lean["values"][3] - 0.3) < 1e-5
    assert plain["note"] and not lean["note"]  # only scipy's added note is missing
    assert lean["doc"] == plain["doc"] and lean["doc"].strip()  # the docstring's own text stays


def test_python_m_optim_run_imports_scipy_without_notes(tmp_path):
    # the command's process asks before anything imports scipy (its first lines), so the notes are skipped
    source = (ROOT / "optim" / "run.py").read_text()
    main = source.split('if __name__ == "__main__":', 1)[1]
    assert main.index("without_notes()") < main.index("run_main()")
    proc = subprocess.run([sys.executable, "-c", "import sys, optim.cli; print(any(m.startswith('scipy') for m in sys.modules))"],
                          capture_output=True, text=True, cwd=ROOT, env=ENV, timeout=300)
    assert proc.stdout.strip() == "False", "optim.run's imports load scipy before without_notes() can act"
