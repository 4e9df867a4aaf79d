"""``optim.stages.registry``: one registry of stages, from which the study schema, the run's order,
report.html's figures and the resumable keys come.

A stage defined here, in the test, and registered, runs a study with its block end to end: its
block is validated (its unknown keys and its own checks named by file, line and key), its typed
section lands in results.json, its text in report.md, its PNG in the run folder and its interactive
figure in report.html; unregistered, its block is an unknown key. References: the core's own
optimum (the toy's section is a hand-computable multiple of it) and the registry's engine stages.
The core's figures in that run are placeholders (tests/optim/placeholder_figures.py); the toy's PNG is its own.
"""
from __future__ import annotations

import json
import struct
import zlib
from dataclasses import dataclass
from typing import Literal

import pytest

from optim import StudyError, pipeline, rundir
from optim.results import Section, StageResult
from optim.schema import Real, Strict
from optim.stages import _abrasion_validation as abrasion_validation
from optim.stages import _bound as bound
from optim.stages import _pareto as pareto
from optim.stages import _route as route
from optim.stages import _search as search
from optim.stages import _sensitivity as sensitivity
from optim.stages import _sweep as sweep
from optim.stages import _transient as transient
from optim.stages import _turning_circle as turning_circle
from optim.stages import _tyres as tyres
from optim.stages import _variants as variants
from optim.stages import _wear as wear
from optim.stages import section_type
from optim.stages.registry import CORE_WEB_FIGURES, STAGES, LazyFigure, ModuleStage, Registry, Stage, resolve
from optim.web import _figures as web
from tests.optim.placeholder_figures import placeholder_figures
from tests.optim.studies import write_study


def _png() -> bytes:
    """A 1 x 1 grey PNG, written by hand."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"\x00\x80")) + chunk(b"IEND", b""))


class ToySpec(Strict):
    factor: Real("weight") = 2.0
    label: Literal["a", "b"] = "a"  # only what the report says: a resume may change it


@dataclass(frozen=True)
class ToySection(Section):
    factor: float
    value: float  # factor x the core's optimum objective [N m]


def _toy_figure(res, folder=None):
    return [web.figure(web.trace("bar", x=["value"], y=[res["toy"]["value"]]))]  # the dict plotly.js reads


class Toy:
    key, block, section, resumable = "toy", ToySpec, ToySection, ("label",)
    finds_optimum, static_figures = False, False
    web_figures = {"toy.png": _toy_figure}

    def applies(self, study):
        return study.block("toy") is not None

    def check(self, study):
        f = study.block("toy").factor
        return [(("toy", "factor"), f"factor {f:g} is more than 10")] if f > 10 else []

    def start(self, study, out, options, caches):
        return None

    def run(self, study, core, ctx):
        block = study.block("toy")
        data = ToySection(factor=block.factor, value=block.factor * core.optimum.objective)
        return StageResult("toy", data=data, markdown=f"## Toy ({block.label})\n\nvalue {data.value:.6f} N m\n\n![toy](toy.png)",
                           figures={"toy.png": _png()})


STUDY = """\
study: toy_study
vehicle: {preset: heavy_passenger_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
objective: {measure: max_axle}
toy:
  factor: FACTOR
"""


def test_the_toy_follows_the_protocol():
    assert isinstance(Toy(), Stage) and all(isinstance(s, Stage) for s in STAGES)


def test_a_registered_stage_runs_a_study_with_its_block_end_to_end(tmp_path):
    with STAGES.registered(Toy()), placeholder_figures():
        assert "toy" in STAGES.study_schema().model_fields and STAGES.resumable()["toy"] == ("label",)
        result = pipeline.run(write_study(tmp_path, STUDY.replace("FACTOR", "3.0"), "toy.yaml"), tmp_path / "out", progress=False)
        out = tmp_path / "out"
        results = json.loads((out / "results.json").read_text())
        assert results["toy"]["factor"] == 3.0
        assert results["toy"]["value"] == pytest.approx(3.0 * results["optimum"]["objective"], rel=1e-12)
        assert "## Toy (a)\n\nvalue " in (out / "report.md").read_text()
        assert (out / "toy.png").read_bytes() == _png()
        assert 'id="fig-toy-0"' in (out / "report.html").read_text()  # the interactive twin of toy.png
        assert rundir.state(out)[0] == "complete" and result.stages["toy"].data.factor == 3.0
        # its resumable key continues the run; another key of its block is refused
        pipeline.run(write_study(tmp_path, STUDY.replace("FACTOR", "3.0") + "  label: b\n", "toy.yaml"), out, progress=False, resume=True,
                     figures=False)  # its report is read, its figure was checked above
        assert "## Toy (b)" in (out / "report.md").read_text()
        with pytest.raises(StudyError, match="fingerprint differs"):
            pipeline.run(write_study(tmp_path, STUDY.replace("FACTOR", "4.0"), "toy.yaml"), out, progress=False, resume=True)
    assert "toy" not in STAGES and "toy" not in STAGES.study_schema().model_fields


def test_its_block_is_validated_with_file_line_and_key(tmp_path):
    with STAGES.registered(Toy()):
        with pytest.raises(StudyError) as info:
            pipeline.load_study(write_study(tmp_path, STUDY.replace("FACTOR", "3.0\n  factr: 1.0"), "toy.yaml"))
        path = tmp_path / "toy.yaml"
        assert info.value.messages == [f"{path}:10: toy.factr: unknown key 'factr' (did you mean 'factor'?)"]
        with pytest.raises(StudyError) as info:
            pipeline.load_study(write_study(tmp_path, STUDY.replace("FACTOR", "30.0"), "toy.yaml"))
        assert info.value.messages == [f"{path}:9: toy.factor: factor 30 is more than 10"]


def test_an_unregistered_stages_block_is_an_unknown_key(tmp_path):
    with pytest.raises(StudyError, match=r"toy\.yaml:8: toy: unknown key 'toy'"):
        pipeline.load_study(write_study(tmp_path, STUDY.replace("FACTOR", "3.0"), "toy.yaml"))


def test_the_engines_stages_in_run_order():
    assert STAGES.keys() == ["search", "sweep", "sensitivity", "bound", "pareto", "variants", "transient", "route", "tyres",
                             "turning_circle", "wear", "abrasion_validation"]
    modules = [search, sweep, sensitivity, bound, pareto, variants, transient, route, tyres,
               turning_circle, wear, abrasion_validation]
    assert [s.module for s in STAGES] == modules
    assert STAGES.blocks() == {m.KEY: m.BLOCK for m in modules if m.BLOCK is not None}
    # each reads its results.json section back by its key (a resumed run, a rebuilt report)
    assert all(issubclass(s.section, Section) and section_type(s.key) is s.section for s in STAGES)
    assert [s.key for s in STAGES if s.finds_optimum] == ["search"] and [s.key for s in STAGES if s.static_figures] == ["tyres", "abrasion_validation"]
    described = STAGES.describe().splitlines()
    assert len(described) == len(modules) and described[0].startswith("search: SearchSpec; resumable: trials, timeout")


def test_each_engine_stage_is_described_as_its_module_says():
    """The registry describes its stages without importing them: the description is the module's own."""
    for stage, module in zip(STAGES, [search, sweep, sensitivity, bound, pareto, variants, transient, route, tyres,
                                      turning_circle, wear, abrasion_validation]):
        assert stage.source == module.__name__ and stage.described is not None
        assert (stage.key, stage.block, stage.section) == (module.KEY, module.BLOCK, module.SECTION)
        assert stage.resumable == tuple(getattr(module, "RESUMABLE", ()))
        for figure in stage.web_figures.values():
            assert isinstance(figure, LazyFigure) and callable(resolve(figure.ref))


def test_a_stage_with_a_block_does_not_apply_without_it():
    study = pipeline.load_study("studies/heavy_passenger_vehicle.yaml")
    assert study.block("sweep") is None and not STAGES["sweep"].applies(study)
    with pytest.raises(TypeError, match="without its description"):
        ModuleStage("optim.stages._sweep")


def test_a_named_builder_is_imported_and_called_when_used():
    """``LazyFigure("module:name")`` calls ``name``; with ``args``, ``name(*args)`` makes the builder (a family of figures)."""
    assert LazyFigure("math:hypot")(3.0, 4.0) == 5.0
    assert LazyFigure("operator:itemgetter", (1,))(["first", "second"]) == "second"


def test_every_web_figure_is_one_the_stage_draws():
    """A stage's interactive figures are named like its PNGs (the report links them by that name)."""
    for stage in STAGES:
        assert all(name.endswith(".png") for name in stage.web_figures)
    core = {"wear_vs_speed.png", "roll_load_transfer.png", "objective_scan.png"}  # drawn by optim.report
    assert set(web.CORE_FIGURES) == core
    # the registry names them, plotly unimported: the same builders
    assert {name: resolve(f.ref) for name, f in CORE_WEB_FIGURES.items()} == web.CORE_FIGURES
    assert len(STAGES.web_figures()) == len(core) + sum(len(s.web_figures) for s in STAGES)  # none shadows another


def test_a_registry_refuses_a_clash_or_an_incomplete_stage():
    reg = Registry([ModuleStage(search)])
    with pytest.raises(ValueError, match="registered already"):
        reg.register(ModuleStage(search))

    class Design(Toy):
        key = "design"  # a core block

    with pytest.raises(ValueError, match="registered already"):
        reg.register(Design())

    class Wrong(Toy):
        resumable = ("nothing",)

    with pytest.raises(ValueError, match="not keys of its block"):
        reg.register(Wrong())
    with pytest.raises(TypeError, match="lacks"):
        reg.register(object())
