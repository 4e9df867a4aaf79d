"""Bad input on every surface ends as exit 2 with one line naming the key, and nothing written.

Each case is input a user may well give (a repeated CSV column, a Latin-1 header, a date column, a map
that is not a map, a tyre file outside the Magic Formula's range ...); the check that refuses it sits
where that input is read. Truth: the exit code, the key named in the message, the file system.
"""
import copy
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from optim import run, rundir
from optim.cli import run_main

ROOT = Path(__file__).resolve().parents[2]
TRUCK_TIR = ROOT / "models" / "tyres" / "data" / "truck_315_80R22_5.tir"
BASE = {"study": "bad_input", "vehicle": {"preset": "heavy_passenger_vehicle"},
        "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [60.0]},
        "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
        "objective": {"measure": "total"}}
BETWEEN = [[60.17, 24.94], [60.18, 24.95]]


def route(r, **extra):
    d = copy.deepcopy(BASE)
    d["route"] = {"routes": [{"name": "r", **r}], "optimise": False, "global_check": 0, "compare_circle": False, **extra}
    return d


def rows(n, fmt):
    return "".join(fmt(i) + "\n" for i in range(n))


CSV = {
    "repeated.csv": "x,y,x\n" + rows(30, lambda i: f"{i * 10},{i % 3},{i}"),
    "latin1.csv": "x,y,h\xe9\n".encode("latin-1") + rows(30, lambda i: f"{i * 10},{i % 3},1").encode(),
    "time_huge.csv": "x,y,time\n" + rows(31, lambda i: f"{i * 10},{i * i % 7},{10.0 ** (i * 10)}"),
    "time_tiny.csv": "x,y,time\n" + rows(200, lambda i: f"{i * 10},{i * i % 7},{i * 5e-12}"),
    "dates.csv": "x,y\n" + rows(28, lambda i: f"2024-01-{i + 1:02d},{i % 3}"),
    "passwd.csv": "x,y\n1,2\nroot:x:0:0:root:/root:/bin/bash,3,4,5,6,7\n",
    "garbage.osm.pbf": b"garbage\x00\x01",
    "empty.osm.pbf": b"",
    "map.txt": b"hello",
}

CASES = {  # name: (study, key, words in the message)
    "two axles at the same x": ({"study": "same_x", "vehicle": {"mass": 2000.0, "yaw_inertia": 3000.0, "axles": [
        {"name": "front", "x": 1.2, "steer": 1.0, "cornering_stiffness": 80000.0},
        {"name": "rear", "x": 1.2, "cornering_stiffness": 80000.0}]},
        "maneuver": {"kind": "fixed_path", "radius": 100.0, "speeds_kmh": [30.0]}}, "vehicle.axles", "both at x = 1.2 m"),
    "a 5000-digit integer": (None, "maneuver.radius", "an integer of 5000 digits"),
    "segment radius 1e-300": (route({"segments": [{"length": 100, "radius": 1e-300, "speed_kmh": 30}]}),
                              "route.routes[0].segments[0].radius", "tighter than 1 m"),
    "radius 1e-9 with profile speeds": (route({"speeds": "profile", "segments": [{"length": 100, "radius": 1e-9, "speed_kmh": 30}]}),
                                        "route.routes[0].segments[0].radius", "tighter than 1 m"),
    "CSV with a repeated column": (route({"csv": {"file": "repeated.csv"}}), "route.routes[0].csv.file", "column 'x' appears 2 times"),
    "CSV with a Latin-1 header": (route({"csv": {"file": "latin1.csv"}}), "route.routes[0].csv.file", "line 1: not UTF-8 (byte 0xe9)"),
    "route step longer than the route": (route({"step": 1000.0, "segments": [{"length": 100, "straight": True, "speed_kmh": 30}]}),
                                         "route.routes[0].step", "longer than the route (100 m)"),
    "CSV times up to 1e300": (route({"csv": {"file": "time_huge.csv"}}), "route.routes[0].csv.file", "time reaches 1e+300 s"),
    "200 points in 1e-9 s": (route({"csv": {"file": "time_tiny.csv"}}), "route.routes[0].csv.file", "less than 0.001 s"),
    "a date column as x": (route({"csv": {"file": "dates.csv"}}), "route.routes[0].csv.file", "column 'x' is not numeric"),
    "OSM file of garbage": (route({"osm": {"map": "garbage.osm.pbf", "between": BETWEEN}}), "route.routes[0].osm.map",
                            "not an OpenStreetMap PBF file"),
    "empty OSM file": (route({"osm": {"map": "empty.osm.pbf", "between": BETWEEN}}), "route.routes[0].osm.map", "the file is empty"),
    "OSM file that is not a PBF": (route({"osm": {"map": "map.txt", "between": BETWEEN}}), "route.routes[0].osm.map",
                                   "a .osm.pbf extract is expected"),
    "tyre file with PEY1 = 5": ({"study": "tir", "vehicle": {"preset": "heavy_passenger_vehicle", "axle_overrides": {
        "front1": {"tyre": {"file": "bad.tir"}}}}, "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [60.0]}},
        "vehicle.axle_overrides.front1.tyre.file", "E = PEY1 (1 + |PEY3|) LEY = 6.459 exceeds 1"),
}


def write_inputs(folder: Path) -> None:
    for name, data in CSV.items():
        (folder / name).write_bytes(data if isinstance(data, bytes) else data.encode())
    (folder / "bad.tir").write_text(re.sub(r"^PEY1\s*=\s*\S+", "PEY1 = 5", TRUCK_TIR.read_text(), flags=re.M))


@pytest.mark.parametrize("case", CASES)
def test_bad_input_is_exit_2_naming_the_key_and_writes_nothing(tmp_path, capsys, case):
    spec, key, words = CASES[case]
    write_inputs(tmp_path)
    path = tmp_path / "study.yaml"
    if spec is None:
        path.write_text(yaml.safe_dump(BASE).replace("radius: 200.0", "radius: " + "9" * 5000))
    else:
        path.write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    assert run_main([str(path), "--out", str(out), "--no-figures"]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err  # one line: no follow-on errors of a stand-in
    assert re.match(rf"error: {re.escape(str(path))}:\d+: {re.escape(key)}: ", lines[0]), lines[0]
    assert words in lines[0] and "Traceback" not in err
    assert not out.exists()


def test_a_csv_parse_error_does_not_echo_the_files_content(tmp_path, capsys):
    write_inputs(tmp_path)
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(route({"csv": {"file": "passwd.csv"}})))
    assert run_main([str(path), "--out", str(tmp_path / "out"), "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert "route.routes[0].csv.file: passwd.csv: not a readable CSV" in err
    assert "root:x:0" not in err and "/bin/bash" not in err


def test_a_route_across_longitude_180_has_the_length_of_its_arc(tmp_path):
    """Points on a 300 m circle around a centre on the antimeridian: the route is the arc, 300 m x the angle."""
    angles = [i * 0.02 for i in range(60)]
    lat0, m_per_deg = 60.0, 111_320.0
    text = "lat,lon\n" + "".join(
        f"{lat0 + 300 * math.sin(a) / m_per_deg:.9f},{(180 + 300 * math.cos(a) / (m_per_deg * math.cos(math.radians(lat0))) + 180) % 360 - 180:.9f}\n"
        for a in angles)
    (tmp_path / "antimeridian.csv").write_text(text)
    assert any(float(line.split(",")[1]) < 0 for line in text.splitlines()[1:])  # it does cross
    from optim.routes import build
    from optim.routes._spec import RouteBlockSpec

    block = RouteBlockSpec.model_validate({"routes": [{"name": "r", "csv": {"file": "antimeridian.csv"}}]})
    r = build(block.routes[0], block.profile, tmp_path)
    assert r.distance == pytest.approx(300 * angles[-1], rel=5e-3)  # the sphere's flattening: a few per mille


def test_a_failed_run_leaves_a_state_the_next_run_cleans(tmp_path, monkeypatch):
    from optim import pipeline

    van = ROOT / "studies" / "light_commercial_vehicle.yaml"
    out = tmp_path / "out"

    def broken(*a, **k):
        raise RuntimeError("a failure inside the run")

    monkeypatch.setattr(pipeline, "_write", broken)
    with pytest.raises(RuntimeError):
        run(van, out, {"figures": False})
    staging = rundir.active_staging(out)
    assert staging is not None and rundir.read_manifest(staging / "run.json")["status"] == "failed"
    monkeypatch.undo()
    run(van, out, {"figures": False})  # the lock is free, and the failed staging goes
    assert rundir.active_staging(out) is None and rundir.state(out)[0] == "complete"
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == [".lock"]


def test_bad_input_found_inside_the_run_removes_its_staging_lock_and_folder(tmp_path, monkeypatch):
    from optim import StudyError, pipeline

    van = ROOT / "studies" / "light_commercial_vehicle.yaml"
    out = tmp_path / "new" / "out"

    def bad(*a, **k):
        raise StudyError("route.routes[0]: bad input found by a stage")

    monkeypatch.setattr(pipeline, "_write", bad)
    with pytest.raises(StudyError):
        run(van, out, {"figures": False})
    assert not (tmp_path / "new").exists()  # the folders this run made are gone, lock and all


def test_bad_input_from_the_command_line_prints_no_traceback_in_a_subprocess(tmp_path):
    write_inputs(tmp_path)
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(route({"osm": {"map": "garbage.osm.pbf", "between": BETWEEN}})))
    done = subprocess.run([sys.executable, "-m", "optim.run", str(path), "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
