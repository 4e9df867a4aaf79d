"""What a newcomer sees in ``optim/``: packages and the documented public modules, no private module.

Every helper sits in the package of what it does (``optim.inputs``, ``optim.runtime``, ``optim.core``,
``optim.reporting``, a feature's package), so the folder reads as the flow of docs/architecture.md.
Each of those packages says in its ``__init__`` which modules it holds, and importing the package
imports none of them (its names are re-exported on first use).
"""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

from tests.test_public_surface import PUBLIC

ROOT = Path(__file__).resolve().parents[1]
HELPERS = ("optim.inputs", "optim.runtime", "optim.core", "optim.reporting")


def _docstring(init: Path) -> str:
    return ast.get_docstring(ast.parse(init.read_text())) or ""


def test_the_top_level_of_optim_holds_no_private_module():
    modules = sorted(p.stem for p in (ROOT / "optim").glob("*.py") if p.name != "__init__.py")
    assert not [m for m in modules if m.startswith("_")], "a private module belongs in a package of optim/"
    assert not [m for m in modules if f"optim.{m}" not in PUBLIC], "a top-level module of optim/ is a documented public one"


def test_every_folder_of_optim_is_a_package_that_says_what_it_holds():
    folders = [p for p in sorted((ROOT / "optim").iterdir()) if p.is_dir() and any(p.glob("*.py"))]
    assert {f"optim.{p.name}" for p in folders} >= set(HELPERS)
    for folder in folders:
        assert (folder / "__init__.py").is_file(), folder.name
        assert _docstring(folder / "__init__.py"), f"optim/{folder.name}/__init__.py says nothing of what it holds"


def test_a_helper_package_names_each_of_its_modules():
    for package in HELPERS:
        folder = ROOT / package.replace(".", "/")
        doc = _docstring(folder / "__init__.py")
        unnamed = sorted(p.stem for p in folder.glob("_*.py") if p.name != "__init__.py" and f"``{p.stem}``" not in doc)
        assert not unnamed, f"{package}'s docstring does not name {unnamed}"


def test_importing_a_helper_package_imports_none_of_its_modules():
    # a fresh interpreter: what importing the packages loads is a property of the process
    code = f"import sys; import {', '.join(HELPERS)}; print(sorted(m for m in sys.modules if m.startswith({HELPERS!r})))"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert out.strip() == str(sorted(HELPERS))
