"""Stored sweep formats: float32 within its stated error, the per-design side table, no compression,
and columns that are the numpy buffers themselves."""
import numpy as np
import pyarrow.parquet as pq
import pytest

from optim.pipeline import load_study
from optim.sweep import _compiled as compiled
from optim.sweep._columns import ColumnWriter
from optim.sweep._model import SweepModel
from optim.sweep._runner import chunk_tables, column_writer, run_sweep, sweep_designs, sweep_model
from optim.sweep._store import FLOAT32_RTOL, _column

STUDY = """
study: formats
vehicle: {preset: heavy_passenger_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
    - {name: Lt, bounds: [1.1, 2.0]}
  constraints:
    - {metric: understeer_gradient, max_rel_change: 0.25}
objective: {measure: max_axle}
sweep: {method: lhs, points: 900, seed: 2, chunk_size: 400, radii: [90.0, 110.0]}
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    path = tmp_path_factory.mktemp("formats") / "s.yaml"
    path.write_text(STUDY)
    return load_study(path)


def stored(study, folder, **options):
    spec = study.block("sweep").model_copy(update=options)
    summary, store, D, model = run_sweep(study, spec, folder, "fp", workers=0, progress=False)
    rows = pq.ParquetDataset(sorted(str(p) for p in store.chunks.glob("part-*.parquet"))).read()
    return summary, store, rows.sort_by([("design_index", "ascending"), ("radius", "ascending"), ("speed", "ascending")])


@pytest.fixture(scope="module")
def reference(study, tmp_path_factory):
    return stored(study, tmp_path_factory.mktemp("ref"))


def test_float32_rows_within_the_stated_error(study, reference, tmp_path):
    _, _, ref = reference
    summary, _, rows = stored(study, tmp_path, precision="float32")
    assert summary["float_rtol"] == FLOAT32_RTOL == 2.0 ** -24
    assert rows.column_names == ref.column_names
    for name in ref.column_names:
        a, b = ref[name].to_numpy(), rows[name].to_numpy()
        if a.dtype == np.float64:
            assert rows.schema.field(name).type == "float"
            tiny = np.abs(a) < np.finfo(np.float32).tiny  # subnormal in float32: absolute error instead
            assert np.all(np.abs(b[~tiny] - a[~tiny]) <= FLOAT32_RTOL * np.abs(a[~tiny])), name
        else:
            assert np.array_equal(a, b), name


def test_side_table_holds_each_design_once_per_radius(study, reference, tmp_path):
    _, _, ref = reference
    summary, store, rows = stored(study, tmp_path, design_table=True, compression="none")
    side = store.read_designs().sort_by([("design_index", "ascending"), ("radius", "ascending")])
    per_design = ["steer[front2]", "Lt", "objective", "understeer_gradient", "equivalent_wheelbase", "feasible"]
    assert side.num_rows == 900 * 2 and rows.num_rows == 900 * 2 * 3
    assert not set(per_design) & set(rows.column_names)
    speed = ref["speed"].to_numpy()
    first_speed = ref.filter(speed == speed.min())  # the reference's rows at the first speed: one per design x radius
    for name in per_design + ["design_index", "radius"]:
        assert np.array_equal(side[name].to_numpy(), first_speed[name].to_numpy()), name
    for name in rows.column_names:
        assert np.array_equal(rows[name].to_numpy(), ref[name].to_numpy()), name
    assert all(pq.read_metadata(p).row_group(0).column(0).compression == "UNCOMPRESSED"
               for p in store.chunks.glob("part-*.parquet"))
    assert summary["bytes"] == store.bytes() > 0


def test_columns_are_the_numpy_buffers():
    x = np.linspace(0.0, 1.0, 1001)
    assert _column(x).buffers()[1].address == x.ctypes.data  # no copy
    flags = np.array([True, False, True] * 11)
    assert _column(flags).to_pylist() == flags.tolist()


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
@pytest.mark.parametrize("precision, design_table", [("float64", False), ("float32", False), ("float64", True),
                                                     ("float32", True)])
def test_columns_written_by_the_compiled_loop_equal_numpys_from_casadis_map(study, precision, design_table):
    spec = study.block("sweep")
    fast, reference = (sweep_model(study, spec.model_copy(update={"backend": b})) for b in ("c", "casadi"))
    D = sweep_designs(study, spec)[:300]
    got, expected = chunk_tables(fast, 7, D, precision, design_table), chunk_tables(reference, 7, D, precision, design_table)
    assert column_writer(fast) is not None and column_writer(reference) is None  # the two routes
    assert got[0].equals(expected[0], check_metadata=True)
    if design_table:
        assert got[1].equals(expected[1], check_metadata=True) and got[1].num_rows == 300 * 2
    else:
        assert got[1] is None and expected[1] is None


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_a_stored_sweep_compiles_its_model_once_for_rows_and_designs(study, tmp_path, monkeypatch):
    """The column writer and the design evaluator (the best designs, the sensitivity stage) load one library:
    gcc takes seconds per model, so a second compile of the same model would double a first run's wait."""
    monkeypatch.setenv("TYREWEAR_CACHE", str(tmp_path / "cache"))
    spec = study.block("sweep")
    fast, reference = (SweepModel.from_study(study, spec.radii, b) for b in ("c", "casadi"))  # new: no memo
    D = sweep_designs(study, spec)[:50]
    ColumnWriter(fast).columns(D)
    got = fast.evaluate(D, 110.0)
    assert [p.suffix for p in (tmp_path / "cache").iterdir()] == [".so"]  # one library, nothing left beside it
    assert fast.evaluator().path == next((tmp_path / "cache").iterdir())
    assert np.array_equal(got, reference.evaluate(D, 110.0))  # casadi's virtual machine, the same bits
