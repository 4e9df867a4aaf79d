"""Reading a study file: bounded, YAML 1.2 core schema, UTF-8, one ``file:line: key: what`` line per problem."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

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
