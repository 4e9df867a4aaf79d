"""The one error type users see: a list of one-line messages, all at once."""
from __future__ import annotations


class StudyError(Exception):
    """Bad input. ``messages`` are complete one-line messages (file:line: path: what)."""

    def __init__(self, messages: str | list[str]) -> None:
        if isinstance(messages, str):
            messages = [messages]
        self.messages = list(messages)
        super().__init__("\n".join(self.messages))


def key_path(loc: tuple) -> str:
    """A key's location as users write it: ``maneuver.speeds_kmh[4]``, ``vehicle.axles[0].load``."""
    out = ""
    for part in loc:
        if isinstance(part, int) and not isinstance(part, bool):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out or "(top level)"
