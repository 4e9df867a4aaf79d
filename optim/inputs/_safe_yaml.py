"""Reading a study file safely: bounded in size, depth and counts, YAML 1.2 core schema, no aliases.

The checks run on PyYAML's event stream (an iterative parser) *before* any tree is built, so a
hostile file costs at most ``MAX_BYTES`` of reading: a billion-laughs alias bomb is refused at its
first alias, 5000-deep nesting at depth ``MAX_DEPTH``, a huge list at item ``MAX_ITEMS``. Every
problem is a ``StudyError`` of the form ``file:line: dotted.key: what``.

Scalars resolve by the YAML 1.2 core schema: ``true``/``false``, ``null``/``~``, decimal, ``0o`` and
``0x`` integers, decimal floats and ``.inf``/``.nan``; everything else is a string. So ``25:00``
(YAML 1.1 sexagesimal), ``yes``/``on``, ``2024-01-01`` and ``1_000`` stay strings, and the typed
schema refuses them where it wants a number.

Files are parsed by libyaml's C parser where PyYAML has it (5-10 times faster per study file than the
pure-Python parser, with the same events, nodes and line marks); a file that libyaml or a check refuses,
and the few texts libyaml reads more leniently (``_parsed``), are parsed again by the pure-Python parser,
whose reading and message decide. So what a file gives, data or message, does not depend on libyaml.
"""
from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

import yaml
from yaml.events import AliasEvent, MappingEndEvent, MappingStartEvent, ScalarEvent, SequenceEndEvent, SequenceStartEvent

from optim.inputs._errors import StudyError, key_path

if TYPE_CHECKING:

    from yaml.nodes import MappingNode, ScalarNode, SequenceNode

MAX_BYTES = 1_000_000  # a study file is a few KB
MAX_DEPTH = 32  # nesting of mappings and lists (the schema needs 6)
MAX_ITEMS = 10_000  # entries of one list or mapping
MAX_NODES = 200_000  # scalars, lists and mappings in the whole file
MAX_STRING = 10_000  # characters of one scalar (a description); names are capped lower by the schema
MAX_INT_DIGITS = 30  # an integer of a study (a seed, a count) has at most 10 digits: longer ones are refused unread
_PLAIN_INT = re.compile(r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+")


class _Loader(yaml.SafeLoader):
    """SafeLoader with the YAML 1.2 core schema's implicit types only."""


_Loader.yaml_implicit_resolvers = {}
for _tag, _pattern, _first in (
    ("tag:yaml.org,2002:bool", r"^(?:true|True|TRUE|false|False|FALSE)$", "tTfF"),
    ("tag:yaml.org,2002:null", r"^(?:~|null|Null|NULL|)$", ["~", "n", "N", ""]),
    ("tag:yaml.org,2002:int", r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$", "-+0123456789"),
    ("tag:yaml.org,2002:float",
     r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$",
     "-+0123456789."),
):
    _Loader.add_implicit_resolver(_tag, re.compile(_pattern), list(_first))


def _int_core(loader: _Loader, node: ScalarNode) -> int:
    text = loader.construct_scalar(node)
    if text.startswith(("0o", "0x")):
        return int(text[2:], 8 if text[1] == "o" else 16)
    return int(text)


_Loader.add_constructor("tag:yaml.org,2002:int", _int_core)  # 1.1's constructor reads "012" as octal


def _refusing(construct: Callable, tag: str) -> Callable:
    """``construct`` that refuses a value its tag cannot hold (``!!int abc``, ``!!bool maybe``) as malformed YAML."""
    kind = tag.rpartition(":")[2]

    def checked(loader: _Loader, node: yaml.Node) -> object:
        try:
            return construct(loader, node)
        except (ValueError, KeyError, TypeError, AttributeError, OverflowError):
            short = isinstance(node.value, str) and len(node.value) <= 40
            shown = repr(node.value) if short else f"(a value of {len(node.value)} characters)"
            raise yaml.constructor.ConstructorError(None, None, f"!!{kind} {shown}: not a valid {kind}",
                                                    node.start_mark) from None

    return checked


for _tag, _construct in list(_Loader.yaml_constructors.items()):
    if _tag is not None:
        _Loader.add_constructor(_tag, _refusing(_construct, _tag))


if yaml.__with_libyaml__:
    class _CLoader(yaml.cyaml.CParser, yaml.constructor.SafeConstructor, yaml.resolver.Resolver):
        """``_Loader`` on libyaml's parser and composer: the same resolvers and constructors (the same dicts)."""

        yaml_implicit_resolvers = _Loader.yaml_implicit_resolvers
        yaml_constructors = _Loader.yaml_constructors

        def __init__(self, stream: str) -> None:
            yaml.cyaml.CParser.__init__(self, stream)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)

    LOADERS: tuple[type, ...] = (_CLoader, _Loader)
else:  # a PyYAML built without libyaml: the pure-Python parser alone
    LOADERS = (_Loader,)


def _dotted(path: tuple) -> str:
    if len(path) > 8:
        path = (*path[:4], "...", *path[-2:])
    return key_path(path)


def read_text(path: Path) -> str:
    """The file's text: at most ``MAX_BYTES``, UTF-8 (a UTF-8 byte-order mark is allowed)."""
    if path.is_symlink() and not path.exists():
        raise StudyError(f"{path}: no such study file (a dangling symlink)")
    if not path.is_file():
        raise StudyError(f"{path}: no such study file" if not path.exists() else f"{path}: not a regular file")
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise StudyError(f"{path}: the file has {size} bytes, more than the limit of {MAX_BYTES} for a study file")
    with open(path, "rb") as fh:
        raw = fh.read(MAX_BYTES + 1)
    if len(raw) > MAX_BYTES:
        raise StudyError(f"{path}: the file is longer than the limit of {MAX_BYTES} bytes for a study file")
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise StudyError(f"{path}:1: (file): the file is UTF-16 (byte-order mark); save it as UTF-8")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise StudyError(f"{path}:{line}: (file): not UTF-8 (byte 0x{raw[exc.start]:02x}); study files are read as "
                         "UTF-8: save it as UTF-8") from None


class _Frame:
    __slots__ = ("kind", "path", "items", "key", "expect_key")

    def __init__(self, kind: str, path: tuple) -> None:
        self.kind, self.path, self.items, self.key, self.expect_key = kind, path, 0, None, kind == "map"


class _Walk:
    """The event stream's state: the open maps and lists, and how many values so far."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.stack: list[_Frame] = []
        self.nodes = 0

    def here(self) -> tuple:
        """The dotted location of the next value."""
        if not self.stack:
            return ()
        top = self.stack[-1]
        if top.kind == "seq":
            return top.path + (top.items,)
        return top.path + ((top.key,) if not top.expect_key and top.key is not None else ())

    def fail(self, ev: yaml.Event, where: tuple, what: str) -> NoReturn:
        raise StudyError(f"{self.path}:{ev.start_mark.line + 1}: {_dotted(where)}: {what}")

    def advance(self, ev: yaml.Event) -> None:
        """A value ended: count it in the list or map that holds it, at most ``MAX_ITEMS`` there."""
        if not self.stack:
            return
        top = self.stack[-1]
        if top.kind == "seq":
            top.items += 1
        elif not top.expect_key:
            top.items += 1
            top.expect_key = True
        if top.items > MAX_ITEMS:
            self.fail(ev, top.path, f"more than {MAX_ITEMS} entries")

    def count(self, ev: yaml.Event) -> None:
        """At most ``MAX_NODES`` values in the file."""
        self.nodes += 1
        if self.nodes > MAX_NODES:
            self.fail(ev, self.here(), f"the file has more than {MAX_NODES} values")

    def expects_key(self) -> _Frame | None:
        """The open map whose next value is a key, if that is where the stream is."""
        top = self.stack[-1] if self.stack else None
        return top if top is not None and top.kind == "map" and top.expect_key else None

    def scalar(self, ev: ScalarEvent) -> None:
        """A plain value (style None, libyaml's ''): at most ``MAX_STRING`` characters, an integer of at most ``MAX_INT_DIGITS`` digits."""
        if len(ev.value) > MAX_STRING:
            self.fail(ev, self.here(), f"a value of {len(ev.value)} characters (the limit is {MAX_STRING})")
        if not ev.style and len(ev.value) > MAX_INT_DIGITS and _PLAIN_INT.fullmatch(ev.value):
            self.fail(ev, self.here(), f"an integer of {len(ev.value.lstrip('+-'))} digits: too large for any value of a study "
                      f"(at most {MAX_INT_DIGITS} digits)")
        top = self.expects_key()
        if top is not None:
            top.key, top.expect_key = ev.value, False
            return
        self.advance(ev)

    def open(self, ev: MappingStartEvent | SequenceStartEvent) -> None:
        """A map or list begins: never as a key, at most ``MAX_DEPTH`` levels deep."""
        top = self.expects_key()
        if top is not None:
            self.fail(ev, top.path, "a key must be a plain value, not a list or mapping")
        self.stack.append(_Frame("map" if isinstance(ev, MappingStartEvent) else "seq", self.here()))
        if len(self.stack) > MAX_DEPTH:
            self.fail(ev, self.stack[-1].path, f"nested more than {MAX_DEPTH} levels deep")

    def close(self, ev: MappingEndEvent | SequenceEndEvent) -> None:
        self.stack.pop()
        self.advance(ev)


class _PureParserDecides(Exception):
    """libyaml read a plain scalar with a ``?`` (``_parsed``): the pure-Python parser reads the file instead."""


def check_events(text: str, path: Path, loader: type = _Loader) -> None:
    """Walk the event stream once (no tree, no recursion) and refuse aliases and anything too big."""
    walk = _Walk(path)
    for ev in yaml.parse(text, Loader=loader):
        if loader is not _Loader and isinstance(ev, ScalarEvent) and not ev.style and "?" in ev.value:
            raise _PureParserDecides
        if isinstance(ev, AliasEvent):
            walk.fail(ev, walk.here(), f"YAML aliases (*{ev.anchor}) are not allowed in a study file: write the value out")
        if isinstance(ev, (ScalarEvent, MappingStartEvent, SequenceStartEvent)):
            walk.count(ev)
        if isinstance(ev, ScalarEvent):
            walk.scalar(ev)
        elif isinstance(ev, (MappingStartEvent, SequenceStartEvent)):
            walk.open(ev)
        elif isinstance(ev, (MappingEndEvent, SequenceEndEvent)):
            walk.close(ev)


def _line_index(node: ScalarNode | MappingNode | SequenceNode, path: tuple = (), index: dict | None = None) -> dict:
    """Map each dotted path of a composed YAML tree to its 1-based line; flag duplicate keys.
    (Recursion is bounded by ``MAX_DEPTH``, checked before.)"""
    if index is None:
        index = {"__duplicates__": []}
    index.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen = set()
        for key_node, value_node in node.value:
            key = key_node.value
            if key in seen:
                index["__duplicates__"].append((path + (key,), key_node.start_mark.line + 1))
            seen.add(key)
            index[path + (key,)] = key_node.start_mark.line + 1
            _line_index(value_node, path + (key,), index)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _line_index(item, path + (i,), index)
    return index


def parse(text: str, path: Path, loader: type = _Loader) -> tuple[yaml.Node | None, object]:
    """(root node, data) of a file's text on one loader, its events checked first. Raises StudyError, or
    yaml.YAMLError where the text is not YAML."""
    check_events(text, path, loader)
    reader = loader(text)
    try:
        node = reader.get_single_node()
        return node, (reader.construct_document(node) if node is not None else None)
    finally:
        reader.dispose()


_LENIENT = re.compile("[\t\ufeff]")  # characters libyaml reads where the pure-Python parser refuses them (_parsed)


def _parsed(text: str, path: Path) -> tuple[yaml.Node | None, object]:
    """``parse`` on libyaml where it reads the file as the pure-Python parser does, else on the pure-Python parser.

    libyaml reads more than the pure-Python parser in three places: tabs between tokens, where YAML allows
    them (``200.0\t# m``), a byte-order mark inside the text (it skips it), and ``?`` inside a plain scalar of
    a flow list or mapping (``[20?, 40]``). A text with a tab or a byte-order mark, one whose events reach a
    plain scalar with a ``?``, and one that libyaml does not parse, are read by the pure-Python parser: its
    reading decides, and its message is the message. Up to where libyaml stops, both give the same events,
    so a check's refusal (an alias, a depth) is the same on either (``tests/optim/inputs/test_safe_yaml.py``
    compares them)."""
    if len(LOADERS) > 1 and not _LENIENT.search(text):
        try:
            return parse(text, path, LOADERS[0])
        except (yaml.YAMLError, _PureParserDecides):
            pass
    return parse(text, path, LOADERS[-1])


def load_yaml(path: Path) -> tuple[dict, dict]:
    """Safe-load a study file: (data, line index of every dotted path). Raises StudyError."""
    path = Path(path)
    text = read_text(path)
    try:
        node, data = _parsed(text, path)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        if mark is None and isinstance(exc, yaml.reader.ReaderError):
            line = text.count("\n", 0, exc.position) + 1
            raise StudyError(f"{path}:{line}: (file): unreadable character U+{exc.character:04X} "
                             f"(control characters are not allowed)") from None
        where = f"{path}:{mark.line + 1}" if mark else str(path)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise StudyError(f"{where}: (file): malformed YAML: {problem}") from None
    except RecursionError:  # unreachable after check_events; kept so no traceback can escape
        raise StudyError(f"{path}: (file): nested too deeply") from None
    if not isinstance(data, dict) or node is None:
        raise StudyError(f"{path}:1: (top level): the study file must be a mapping of keys (study, vehicle, maneuver, ...)")
    bad_keys = [k for k in data if not isinstance(k, str)]
    lines = _line_index(node)
    dups = lines.pop("__duplicates__")
    if dups:
        raise StudyError([f"{path}:{ln}: {_dotted(p)}: duplicate key" for p, ln in dups])
    if bad_keys:
        raise StudyError(f"{path}:1: {bad_keys[0]}: keys must be names, not {type(bad_keys[0]).__name__}")
    return data, lines
