"""Each benchmark writes what it measured into docs/performance.md, and nowhere else.

``record("end_to_end", main)`` runs the benchmark's ``main()`` with its printed Markdown also
captured, then replaces the block between ``<!-- benchmark: end_to_end -->`` and
``<!-- /benchmark: end_to_end -->`` of docs/performance.md with a line saying when, on what machine
and at what load it was measured, the command, and the printed tables. ``--no-record`` (taken off
the command line before ``main`` sees it) only prints, e.g. to check that a benchmark works.
"""
from __future__ import annotations

import contextlib
import io
import os
import platform
import re
import sys
import time
from pathlib import Path

PAGE = Path(__file__).resolve().parent.parent / "docs" / "performance.md"


def machine() -> str:
    """The CPU model, core count, OS and Python: what a figure was measured on."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def _load() -> str:
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:
        return "unknown"


class _Tee(io.TextIOBase):
    def __init__(self, *streams):
        self.streams = streams

    def write(self, s):
        for st in self.streams:
            st.write(s)
        return len(s)

    def flush(self):
        for st in self.streams:
            st.flush()


def block(name: str, command: str, started: str, load0: str, load1: str, text: str) -> str:
    body = re.sub(r"^(#{1,3}) ", r"#### ", text.strip(), flags=re.M)  # the script's headings sit below the page's
    if "|---" not in body:  # a script that prints aligned text, not Markdown tables: kept as it prints
        body = f"```text\n{text.strip()}\n```"
    return (f"<!-- benchmark: {name} -->\n"
            f"Measured {started} by `{command}` on {machine()}; load average {load0} at the start, {load1} at the end.\n\n"
            f"{body}\n<!-- /benchmark: {name} -->")


def write_block(name: str, new: str, page: Path = PAGE) -> None:
    text = page.read_text(encoding="utf-8")
    pattern = re.compile(rf"<!-- benchmark: {re.escape(name)} -->.*?<!-- /benchmark: {re.escape(name)} -->", re.S)
    if pattern.search(text):
        text = pattern.sub(lambda _m: new, text, count=1)
    else:
        text = text.rstrip("\n") + f"\n\n### `benchmarks/{name}.py`\n\n{new}\n"
    page.write_text(text if text.endswith("\n") else text + "\n", encoding="utf-8")


def record(name: str, main, page: Path = PAGE):
    """Run ``main()``; unless ``--no-record`` is given, write its output into ``page``'s block ``name``."""
    keep = "--no-record" not in sys.argv
    sys.argv = [a for a in sys.argv if a != "--no-record"]
    command = " ".join(["python", f"benchmarks/{name}.py", *sys.argv[1:]])
    started, load0 = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), _load()
    captured = io.StringIO()
    with contextlib.redirect_stdout(_Tee(sys.stdout, captured)):
        status = main()
    if keep:
        write_block(name, block(name, command, started, load0, _load(), captured.getvalue()), page)
        print(f"(written into {page.relative_to(page.parent.parent)})", file=sys.stderr)
    return status
