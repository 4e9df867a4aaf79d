"""Each benchmark writes what it measured into docs/performance.md, and nowhere else.

``record("end_to_end", main)`` runs the benchmark's ``main()`` with its printed Markdown also
captured, then replaces the block between ``<!-- benchmark: end_to_end -->`` and
``<!-- /benchmark: end_to_end -->`` of docs/performance.md with a line saying when, on what machine
and at what load it was measured, the command, and the printed tables. ``--no-record`` (taken off
the command line before ``main`` sees it) only prints, e.g. to check that a benchmark works.

The page's goals table (between ``<!-- goals -->`` and ``<!-- /goals -->``) is made again from every block
each time one is written (``goals_table``): each row of a block's tables with a goal, its measurement, whether
it is met, and the block's date and load.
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
    text = GOALS.sub(lambda _m: f"<!-- goals -->\n{goals_table(text)}\n<!-- /goals -->", text, count=1)
    page.write_text(text if text.endswith("\n") else text + "\n", encoding="utf-8")


GOALS = re.compile(r"<!-- goals -->.*?<!-- /goals -->", re.S)
_BLOCK = re.compile(r"<!-- benchmark: (\S+) -->\n(.*?)<!-- /benchmark: \1 -->", re.S)
_NUMBER = r"\d+(?:\.\d+)?(?:e[+-]?\d+)?"


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _tables(body: str):
    """(header cells, rows of cells) of each Markdown table in ``body``."""
    lines = body.splitlines()
    for i in range(len(lines) - 1):
        if lines[i].startswith("|") and lines[i + 1].startswith("|---") and (i == 0 or not lines[i - 1].startswith("|")):
            rows = []
            for line in lines[i + 2:]:
                if not line.startswith("|"):
                    break
                rows.append(_cells(line))
            yield _cells(lines[i]), rows


def _value(text: str, pick=min) -> tuple[float, str] | None:
    """The leading number of ``text`` (of a range "a-b", the one ``pick`` takes) and its unit."""
    m = re.match(rf"({_NUMBER})(?:-({_NUMBER}))?\s*([a-zA-Z%/]*)", text)
    if m is None:
        return None
    return pick(float(m.group(1)), float(m.group(2) or m.group(1))), m.group(3)


def verdict(goal: str, measured: str) -> str:
    """"yes" or "no" where the goal cell says so, or its bound and the measurement can be compared; else "-"."""
    if "not met" in goal:
        return "no"
    if re.search(r":\s*met\b", goal):
        return "yes"
    m = re.match(rf"(<=|>=)\s*({_NUMBER})\s*([a-zA-Z%/]*)", goal)
    if m is None:
        return "-"
    at_most = m.group(1) == "<="
    share = re.search(rf"\(({_NUMBER})(%|x)\)|:\s*({_NUMBER})x", goal)  # the measurement as a share of the goal
    if share is not None:
        r = float(share.group(1)) / 100 if share.group(2) == "%" else float(share.group(1) or share.group(3))
        return "yes" if (r <= 1 if at_most else r >= 1) else "no"
    got = _value(measured, max if at_most else min)  # a range meets the goal only as a whole
    if got is None or got[1] != m.group(3):
        return "-"
    return "yes" if (got[0] <= float(m.group(2)) if at_most else got[0] >= float(m.group(2))) else "no"


def goals_table(page_text: str) -> str:
    """Every goal of the page's benchmark blocks: a row per table row with a goal."""
    out = ["| benchmark | what | goal | measured | met | measured on | load average |", "|---|---|---|---|---|---|---|"]
    for name, body in _BLOCK.findall(page_text):
        when = re.search(r"Measured (\d{4}-\d\d-\d\d[ \d:-]*UTC)", body)
        load = re.search(rf"load average ({_NUMBER}(?:-{_NUMBER})?)", body)
        for header, rows in _tables(body):
            lower = [h.lower() for h in header]
            at = next((i for i, h in enumerate(lower) if h.startswith("goal")), None)
            if at is None:
                continue
            for row in rows:
                if len(row) != len(header) or row[at] in ("", "-"):
                    continue
                if "measured" in lower:
                    measured = row[lower.index("measured")]
                else:
                    measured = "; ".join(f"{header[i]}: {row[i]}" for i in range(1, len(row)) if i != at)
                goal = row[at] if header[at].lower() == "goal" else f">= {row[at]} {header[at][4:].strip(' []')}"
                if "share of the goal" in lower:
                    goal += f" ({row[lower.index('share of the goal')]})"
                out.append(f"| `{name}` | {row[0]} | {goal} | {measured} | {verdict(goal, measured)} | "
                           f"{when.group(1) if when else '-'} | {load.group(1) if load else '-'} |")
    return "\n".join(out)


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
