"""Reading a study file: bounded, YAML 1.2 core schema, UTF-8, one ``file:line: key: what`` line per problem."""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from optim import StudyError
from optim.inputs import _safe_yaml as safe_yaml
from optim.inputs._safe_yaml import load_yaml
from optim.pipeline import load_study

ROOT = Path(__file__).resolve().parents[3]
GOOD = (ROOT / "studies" / "light_commercial_vehicle.yaml").read_text()
LINE = re.compile(r"^.+:\d+: [^:]+: .+$")  # file:line: key: what


def error_of(tmp_path, data: bytes | str, loader=load_yaml) -> str:
    p = tmp_path / "s.yaml"
    p.write_bytes(data if isinstance(data, bytes) else data.encode())
    with pytest.raises(StudyError) as exc:
        loader(p)
    assert len(exc.value.messages) >= 1
    return exc.value.messages[0]


def test_core_schema_scalars(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("a: 25:00\nb: yes\nc: 2024-01-01\nd: 1_000\ne: 3.0e5\nf: 0x1F\ng: 0o17\nh: 012\ni: ~\nj: true\nk: 1e5\nl: .5\n")
    data, _ = load_yaml(p)
    # YAML 1.1 would give 1500, True, a date, 1000; YAML 1.2 core: strings
    assert data["a"] == "25:00" and data["b"] == "yes" and data["c"] == "2024-01-01" and data["d"] == "1_000"
    assert data["e"] == 3.0e5 and data["f"] == 31 and data["g"] == 15 and data["h"] == 12  # 012 is decimal in 1.2
    assert data["i"] is None and data["j"] is True and data["k"] == 1e5 and data["l"] == 0.5


def test_sexagesimal_mass_is_refused_with_its_key(tmp_path):
    msg = error_of(tmp_path, GOOD.replace("preset: light_commercial_vehicle", "preset: light_commercial_vehicle\n  mass: 25:00"),
                   load_study)
    assert "vehicle.mass" in msg and "25:00" in msg and LINE.match(msg)


def test_alias_bomb_is_refused_at_the_first_alias_in_bounded_memory(tmp_path):
    levels = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    levels += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, 10)]  # 10**10 strings expanded
    p = tmp_path / "bomb.yaml"
    p.write_text("\n".join(levels) + "\n")
    code = ("import resource, sys; resource.setrlimit(resource.RLIMIT_AS, (512 << 20, 512 << 20));"
            "from optim.inputs._safe_yaml import load_yaml; from optim.inputs._errors import StudyError\n"
            f"try: load_yaml({str(p)!r})\nexcept StudyError as e: print(e); sys.exit(2)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert "bomb.yaml:2: a1[0]: YAML aliases (*a0) are not allowed" in proc.stdout


def test_deep_nesting_is_refused_without_recursion(tmp_path):
    msg = error_of(tmp_path, "a: " + "[" * 5000 + "]" * 5000 + "\n")
    assert f"nested more than {safe_yaml.MAX_DEPTH} levels deep" in msg and msg.startswith(str(tmp_path / "s.yaml") + ":1: a[0]")


@pytest.mark.parametrize("data, needle", [
    ("name: caf\xe9\n".encode("latin-1"), "s.yaml:1: (file): not UTF-8 (byte 0xe9)"),
    ("a: 1\n".encode("utf-16"), "s.yaml:1: (file): the file is UTF-16"),
    (b"a: 1\nb: \x07\n", "s.yaml:2: (file): unreadable character U+0007"),
    ("a: [" + ",".join(["1"] * 20_000) + "]\n", f"s.yaml:1: a: more than {safe_yaml.MAX_ITEMS} entries"),
    ("a: " + "x" * 20_000 + "\n", "s.yaml:1: a: a value of 20000 characters"),
    ("a: 1\na: 2\n", "s.yaml:2: a: duplicate key"),
    ("[1]: 2\n", "a key must be a plain value"),
    ("a: [1,\n", "malformed YAML"),
    ("a: 1\nb: !!int study\n", "s.yaml:2: (file): malformed YAML: !!int 'study': not a valid int"),  # a tag its value cannot hold
    ("a: !!bool maybe\n", "s.yaml:1: (file): malformed YAML: !!bool 'maybe': not a valid bool"),
    ("- 1\n", "s.yaml:1: (top level): the study file must be a mapping"),
])
def test_bad_files_are_one_line_errors(tmp_path, data, needle):
    msg = error_of(tmp_path, data)
    assert needle in msg and LINE.match(msg), msg


def test_file_size_is_capped_before_reading(tmp_path):
    p = tmp_path / "big.yaml"
    with open(p, "wb") as fh:
        fh.truncate(safe_yaml.MAX_BYTES + 1)  # sparse: costs no disk
    with pytest.raises(StudyError, match="more than the limit of 1000000"):
        load_yaml(p)


def test_merge_key_is_not_special(tmp_path):
    msg = error_of(tmp_path, GOOD + "<<: {study: other}\n", load_study)
    assert "unknown key '<<'" in msg


# ---------------------------------------------------------------- libyaml and the pure-Python parser read alike
STUDIES = sorted((ROOT / "studies").rglob("*.yaml"))
PURE = safe_yaml._Loader
needs_libyaml = pytest.mark.skipif(len(safe_yaml.LOADERS) < 2, reason="this PyYAML has no libyaml")


def events(text: str, loader: type) -> list[tuple]:
    """Every event with its value, anchor, plain or quoted style and start and end marks."""
    import yaml

    return [(type(ev).__name__, getattr(ev, "value", None), getattr(ev, "anchor", None), getattr(ev, "style", None) or None,
             ev.start_mark.line, ev.start_mark.column, ev.end_mark.line, ev.end_mark.column)
            for ev in yaml.parse(text, Loader=loader)]


def nodes(node) -> list[tuple]:
    """The tree as (kind, tag, value or size, style, start line, column, end line, column), depth first."""
    out, stack = [], [node]
    while stack:
        n = stack.pop()
        value = n.value if isinstance(n.value, str) else len(n.value)
        style = getattr(n, "style", None) or getattr(n, "flow_style", None)  # plain: None (pure) or "" (libyaml)
        out.append((type(n).__name__, n.tag, value, style or None, n.start_mark.line, n.start_mark.column,
                    n.end_mark.line, n.end_mark.column))
        if not isinstance(n.value, str):
            stack += [part for item in n.value for part in (item if isinstance(item, tuple) else (item,))]
    return out


@needs_libyaml
@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.relative_to(ROOT / "studies").as_posix())
def test_libyaml_gives_the_pure_parsers_events_nodes_and_lines_for_every_shipped_study(path):
    text = safe_yaml.read_text(path)
    assert events(text, safe_yaml.LOADERS[0]) == events(text, PURE)
    (c_node, c_data), (py_node, py_data) = safe_yaml.parse(text, path, safe_yaml.LOADERS[0]), safe_yaml.parse(text, path, PURE)
    assert nodes(c_node) == nodes(py_node) and c_data == py_data
    assert safe_yaml._line_index(c_node) == safe_yaml._line_index(py_node)
    assert not safe_yaml._LENIENT.search(text)  # and libyaml's parse ran to its end above: load_yaml reads it on libyaml


def outcome(tmp_path, text: str) -> tuple:
    """What load_yaml makes of a text: ("read", data, lines), or ("refused", the messages of its StudyError)."""
    p = tmp_path / "s.yaml"
    p.write_text(text, encoding="utf-8")
    try:
        return ("read", *load_yaml(p))
    except StudyError as exc:
        return "refused", exc.messages


BROKEN = [
    GOOD.replace("maneuver:", "maneuver: [", 1),  # an unclosed list
    GOOD.replace("kind:", "kind: 'step", 1),  # an unclosed quote
    GOOD + "deep: " + "[" * 40 + "]" * 40 + "\n",  # past the depth limit
    GOOD + "again: *nothing\n",  # an alias (of no anchor)
    GOOD.replace("study:", "study: &s", 1) + "copy: *s\n",  # an anchor and its alias
    GOOD + "study: twice\n",  # a duplicate key
    GOOD + "bell: \x07\n",  # a control character
    GOOD + "x: {a: 1, a\n",  # an unclosed mapping at the end
    # what libyaml reads and the pure-Python parser refuses: read by the pure-Python parser (load_yaml's _parsed)
    GOOD.replace("speeds_kmh: [", "speeds_kmh: [20?, ", 1),
    GOOD.replace("\nmaneuver:", "\nmaneuver:\t# a tab before a comment", 1),
]
BOM_INSIDE = GOOD.replace("\nmaneuver:", "\n\ufeffmaneuver:", 1)  # libyaml skips it; the pure-Python parser keeps it


@needs_libyaml
def test_a_broken_file_gives_the_pure_parsers_message_on_libyaml_too(tmp_path, monkeypatch):
    with_libyaml = [outcome(tmp_path, text) for text in BROKEN]
    monkeypatch.setattr(safe_yaml, "LOADERS", (PURE,))
    pure = [outcome(tmp_path, text) for text in BROKEN]
    assert with_libyaml == pure
    assert all(o[0] == "refused" and len(o[1]) >= 1 and LINE.match(o[1][0]) for o in pure), pure  # file:line: key: what
    assert all("malformed YAML" in o[1][0] for o in pure[-2:])  # what libyaml alone would have read
    # a byte-order mark inside the text: part of the key, as the pure-Python parser reads it (the schema refuses the key)
    assert "\ufeffmaneuver" in outcome(tmp_path, BOM_INSIDE)[1]
    monkeypatch.undo()
    assert "\ufeffmaneuver" in outcome(tmp_path, BOM_INSIDE)[1]


MUTATIONS = ["\t", " ", "\n", "\r", "\x85", "\u2028", ":", ": ", "- ", "[", "]", "{", "}", ",", "&a ", "*a", "!!int ", "!!str ",
             "%YAML 1.2\n", "---\n", "...\n", "'", '"', "#", " #", "|", ">", "?", "? ", "\x07", "\ufeff", "\u00e9", "0x", "1e5",
             "~", "\\", "-", "<<: ", "\xa0"]


# 50 examples, about 8 ms each (the pure-Python parse most of it); FUZZ_EXAMPLES=5000 is the long run
@needs_libyaml
@settings(max_examples=int(os.environ.get("FUZZ_EXAMPLES", "50")), derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.integers(0, len(GOOD)), st.sampled_from(MUTATIONS), st.integers(0, 4)), min_size=1, max_size=4))
def test_a_mutated_study_reads_alike_on_libyaml_and_the_pure_parser(tmp_path, monkeypatch, edits):
    """The shipped van study with characters inserted and deleted (the characters where the parsers' readings of
    YAML differ, as those of its syntax): load_yaml's data, lines or messages are those of the pure-Python parser."""
    text = GOOD
    for at, insert, cut in edits:
        text = text[:at] + insert + text[at + cut:]
    with_libyaml = outcome(tmp_path, text)
    with monkeypatch.context() as m:
        m.setattr(safe_yaml, "LOADERS", (PURE,))
        assert outcome(tmp_path, text) == with_libyaml
