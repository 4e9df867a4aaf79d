"""Anchors of markdown headings, as GitHub makes them: the paper's table of contents and report.html's links."""
from __future__ import annotations


def anchor(heading: str) -> str:
    """GitHub's anchor of a markdown heading: lower case, punctuation dropped, spaces to hyphens."""
    keep = "".join(c for c in heading.lower() if c.isalnum() or c in " -_")
    return keep.replace(" ", "-")
