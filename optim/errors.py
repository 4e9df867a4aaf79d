"""The one error type users see: a list of one-line messages, all at once."""
from __future__ import annotations


class StudyError(Exception):
    """Bad input. ``messages`` are complete one-line messages (file:line: path: what)."""

    def __init__(self, messages):
        if isinstance(messages, str):
            messages = [messages]
        self.messages = list(messages)
        super().__init__("\n".join(self.messages))
