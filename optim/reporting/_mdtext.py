"""Text from a study in report.md: shown as the words it is, never as markup a viewer would act on.

Study text (the description, claims, notes, labels, names) may hold anything a YAML string can. In
report.md it is escaped so that a markdown viewer shows it literally: ``<``, ``>`` and ``&`` become
entities (no raw HTML, no autolink), ``![`` loses its image meaning (no file is ever loaded), and
control characters are dropped. Emphasis, code and ordinary links still read as markdown.
"""
from __future__ import annotations

import re

# C0 controls but tab and newline, DEL, and C1 controls: never in report.md
CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")


def printable(text: str) -> str:
    """``text`` without control characters (tab and newline kept; CR dropped)."""
    return CONTROL.sub("", str(text))


def md_text(text: str) -> str:
    """Study text for a markdown paragraph of report.md."""
    text = printable(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return text.replace("![", "!\\[")


def md_cell(text: str) -> str:
    """Study text for one cell of a markdown table (one line, ``|`` escaped)."""
    return md_text(text).replace("\n", " ").replace("\t", " ").replace("|", "\\|")


def md_code(name: str) -> str:
    """A name from the study as inline code where that is safe, else as escaped text."""
    return f"`{name}`" if re.fullmatch(r"[\w.+\- ]+", name) else md_cell(name)
