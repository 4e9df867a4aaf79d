"""Numbers in the documents, quoted from the committed reports.

A number in ``README.md`` or ``docs/*.md`` that a shipped study computed is written as a quote:
a Markdown link to the report it comes from, whose title says where in the report it stands::

    [-3.07 %](../results/heavy_passenger_vehicle/report.md "Optimum > Objective #3")

The title is ``[SECTION > ]PHRASE[ #k]``: the ``k``-th number (default the first) after
``PHRASE``, which occurs exactly once in the report (or in its section ``SECTION``, a heading
that starts with these words). The link text holds one number, written as the report writes it.
A quote needs no upkeep: when the reports are regenerated, ``python -m optim.docs`` rewrites
every quoted number from them, and ``python -m optim.docs --check`` (and ``tests/test_docs.py``)
fails on a quote that disagrees with its report or no longer finds its place. Benchmark figures
are not quoted: the benchmarks write their own rows into ``docs/performance.md``.
"""

from __future__ import annotations

import argparse
import re
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# A number as reports write it: signed, with an optional decimal part, thousands separated by
# commas, or an exponent; never the digit of a name such as front2 or s_2.
NUMBER = re.compile(r"(?<![\w.])[-+\u2212]?(?:\d{1,3}(?:,\d{3})+|\d+)(?:\.\d+)?(?:e[-+]?\d+)?(?![\w])")
QUOTE = re.compile(r"\[(?P<text>[^\]\n]*)\]\((?P<path>[^)\s]*results/[^)\s]*\.md) \"(?P<title>[^\"\n]+)\"\)")
HEADING = re.compile(r"^#{1,6} +(.*)$", re.M)


@dataclass(frozen=True)
class Quote:
    doc: Path
    line: int
    start: int  # span of the whole link in the document's text
    end: int
    text: str
    report: Path
    title: str

    def where(self, root: Path = ROOT) -> str:
        return f"{self.doc.relative_to(root)}:{self.line}"


class QuoteError(ValueError):
    pass


def documents(root: Path = ROOT) -> list[Path]:
    """The documents whose quotes are kept: the README and every page of docs/."""
    return [root / "README.md", *sorted((root / "docs").glob("*.md"))]


def quotes(doc: Path, root: Path = ROOT) -> list[Quote]:
    text = doc.read_text(encoding="utf-8")
    found = []
    for m in QUOTE.finditer(text):
        report = (doc.parent / m["path"]).resolve()
        found.append(Quote(doc, text.count("\n", 0, m.start()) + 1, m.start(), m.end(),
                           m["text"], report, m["title"]))
    return found


def _scope(report_text: str, section: str | None) -> str:
    if section is None:
        return report_text
    heads = [m for m in HEADING.finditer(report_text) if m[1].strip().startswith(section)]
    if len(heads) != 1:
        raise QuoteError(f"{len(heads)} sections start with {section!r}")
    nxt = HEADING.search(report_text, heads[0].end())
    # a section runs to the next heading of the same or a higher level
    level = len(report_text[heads[0].start():].split(" ", 1)[0])
    while nxt and len(nxt[0].split(" ", 1)[0]) > level:
        nxt = HEADING.search(report_text, nxt.end())
    return report_text[heads[0].end(): nxt.start() if nxt else len(report_text)]


def value(report_text: str, title: str) -> str:
    """The number a quote's title points at, as the report writes it."""
    section, _, phrase = title.rpartition(" > ")
    k = 1
    m = re.fullmatch(r"(.*?) #(\d+)", phrase)
    if m:
        phrase, k = m[1], int(m[2])
    scope = _scope(report_text, section or None)
    n = scope.count(phrase)
    if n != 1:
        raise QuoteError(f"{phrase!r} occurs {n} times" + (f" in section {section!r}" if section else ""))
    after = scope[scope.index(phrase) + len(phrase):]
    numbers = NUMBER.findall(after[:2000])
    if len(numbers) < k:
        raise QuoteError(f"fewer than {k} numbers after {phrase!r}")
    return numbers[k - 1]


def resolve(q: Quote, cache: dict[Path, str], root: Path = ROOT, results: Path | None = None) -> str:
    """The quote's link text with its number as the report has it now (in ``results``, when given,
    instead of the repository's ``results/``)."""
    path = q.report
    if results is not None:
        path = Path(results) / q.report.relative_to(root / "results")
    if path not in cache:
        if not path.is_file():
            raise QuoteError(f"no report {path}")
        cache[path] = path.read_text(encoding="utf-8")
    numbers = NUMBER.findall(q.text)
    if len(numbers) != 1:
        raise QuoteError(f"the link text {q.text!r} must hold exactly one number")
    new = value(cache[path], q.title)
    return NUMBER.sub(lambda _m: new, q.text, count=1)


def sync(root: Path = ROOT, write: bool = True, results: Path | None = None) -> tuple[list[str], list[str]]:
    """Rewrite every quote from its report; return (changed, errors), one line each.

    ``results``: read the reports from this folder (laid out as ``results/``) instead, e.g. to see
    what freshly generated reports would change before they are committed."""
    changed, errors = [], []
    cache: dict = {}
    for doc in documents(root):
        if not doc.is_file():
            continue
        text = doc.read_text(encoding="utf-8")
        out, pos = [], 0
        for q in quotes(doc, root):
            try:
                new = resolve(q, cache, root, results)
            except QuoteError as err:
                errors.append(f"{q.where(root)}: [{q.text}] \"{q.title}\": {err}")
                continue
            if new != q.text:
                changed.append(f"{q.where(root)}: {q.text} -> {new} ({q.report.relative_to(root)}, \"{q.title}\")")
                out += [text[pos:q.start], f"[{new}]" + text[q.start + len(q.text) + 2: q.end]]
                pos = q.end
        if write and pos:
            doc.write_text("".join(out) + text[pos:], encoding="utf-8")
    return changed, errors


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m optim.docs", description=(
        "Rewrite every number the documents quote from the committed reports (results/*/report.md)."))
    ap.add_argument("--check", action="store_true",
                    help="change nothing; exit 1 if a quote disagrees with its report")
    ap.add_argument("--results", type=Path, default=None,
                    help="read the reports from this folder (laid out as results/) instead of results/")
    args = ap.parse_args(argv)
    changed, errors = sync(write=not args.check, results=args.results)
    for line in changed:
        print(("differs: " if args.check else "updated: ") + line)
    for line in errors:
        print("error: " + line, file=sys.stderr)
    if errors or (args.check and changed):
        return 1
    print(f"{sum(len(quotes(d)) for d in documents() if d.is_file())} quotes agree with their reports")
    return 0


if __name__ == "__main__":
    sys.exit(main())
