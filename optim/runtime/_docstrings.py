"""Imports of scipy without the docstring notes it writes as each function is defined.

scipy parses the numpydoc docstring of about 280 of its functions while its submodules are imported
(``scipy._lib._docscrape.FunctionDoc``: the array-API capability notes, the ``rng`` keyword's and the
batching notes) and writes them back with a note added: about 0.25 s of CPU, two thirds of importing
``scipy.linalg``, ``special``, ``optimize`` and ``sparse.linalg``. The ``python -m optim.run`` process
reads no docstring, so it imports scipy with each such docstring left as written (``without_notes``,
before scipy is first imported). The functions and their signatures are scipy's own; only the added notes
are missing, and only in that process. With another scipy layout (no ``FunctionDoc`` where it is looked
up), or once scipy is imported, it does nothing.
"""
from __future__ import annotations

import importlib
import sys
from collections.abc import Callable

# the scipy modules whose decorators parse a docstring, by the name each looks FunctionDoc up under
_PARSERS = ("scipy._lib._array_api", "scipy._lib._util", "scipy._lib.deprecation")


class _Unparsed:
    """What a scipy decorator reads of ``FunctionDoc(f)``: no section (each an empty list, appended to and
    dropped), and as text the docstring as written after the first line, which the decorators cut off as the
    signature."""

    def __init__(self, func: Callable, *args: object, **kwargs: object) -> None:
        self.doc = func.__doc__ or ""
        self.sections: dict[str, list] = {}

    def __getitem__(self, key: str) -> list:
        return self.sections.setdefault(key, [])

    def __setitem__(self, key: str, value: list) -> None:
        self.sections[key] = value

    def __str__(self) -> str:
        return "\n" + self.doc


def without_notes() -> bool:
    """Make scipy's submodules, imported from now on in this process, skip parsing docstrings; True if done."""
    if any(name == "scipy" or name.startswith("scipy.") for name in sys.modules):
        return False  # too late: the notes of the loaded submodules are written, the rest would differ
    try:
        modules = [importlib.import_module(name) for name in _PARSERS]
    except ImportError:
        return False
    if not all(hasattr(module, "FunctionDoc") for module in modules):
        return False
    for module in modules:
        module.FunctionDoc = _Unparsed  # type: ignore[attr-defined]  # scipy's module global, read at each decoration
    return True
