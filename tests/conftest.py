"""Make the project root importable when pytest is run as ``pytest`` (``python -m pytest``
from the root already puts it on sys.path)."""
import sys
from pathlib import Path

ROOT = str(Path(__file__).resolve().parents[1])
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)
