"""The report machinery every stage shares; each stage's own text and figures sit in its feature's package.

- ``_figures``: ``@figure`` and ``Renderer``, the PNGs drawn lazily, in another process while the run
  computes on;
- ``_plots``: the core's figures and the helpers the stages' figures draw with (units on every axis);
- ``_colours``: one colour per axle, the same in report.md's PNGs and report.html's figures;
- ``_mdtext``: study text in report.md shown as the words it is, never as markup;
- ``_anchor``: the anchors of markdown headings (the paper's contents, report.html's links);
- ``_numbers``: numbers in report text that would print the machine's rounding (residuals);
- ``_answer``: the run's answer in two lines, printed when ``python -m optim.run`` ends.

Its modules are private; the names below are re-exported, imported on first use (``_figures`` and
``_plots`` import matplotlib).
"""
from __future__ import annotations

from optim import _exported

_API = {
    "figure": "optim.reporting._figures",
    "Renderer": "optim.reporting._figures",
    "to_png": "optim.reporting._plots",
    "COLOURS": "optim.reporting._colours",
    "axle_colour": "optim.reporting._colours",
    "md_text": "optim.reporting._mdtext",
    "md_cell": "optim.reporting._mdtext",
    "md_code": "optim.reporting._mdtext",
    "anchor": "optim.reporting._anchor",
    "rounding_text": "optim.reporting._numbers",
}
__all__ = list(_API)


def __getattr__(name: str) -> object:
    return _exported(__name__, _API, name)
