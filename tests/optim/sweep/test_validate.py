"""Bad sweep blocks: one clear line per problem, naming the dotted key."""
import pytest

from optim import StudyError
from optim.pipeline import load_study

BASE = """
study: bad_sweep
vehicle: {{preset: heavy_passenger_vehicle}}
maneuver: {{kind: {kind}, radius: 100.0, steer_deg: 1.0, speeds_kmh: [20, 60]}}
{design}
sweep: {sweep}
"""
DESIGN = "design: {variables: [{name: steer, axle: front2, bounds: [0.3, 1.0]}, {name: Lt, bounds: [1.1, 2.0]}]}"


@pytest.mark.parametrize("kind,design,sweep,expected", [
    ("fixed_path", DESIGN, "{method: lhs}", "sweep: method lhs needs points"),
    ("fixed_path", DESIGN, "{method: sobol, points: 8, levels: 3}", "sweep: levels is for method grid"),
    ("fixed_path", DESIGN, "{method: grid}", "sweep: method grid needs points or levels"),
    ("fixed_path", DESIGN, "{method: grid, levels: [3, 3, 3]}", "sweep.levels: 3 levels for 2 design variables"),
    ("step_steer", DESIGN, "{method: lhs, points: 8, radii: [50.0]}", "sweep.radii: radii need maneuver kind fixed_path"),
    ("fixed_path", "", "{method: lhs, points: 8}", "sweep: a sweep needs a design block"),
    ("fixed_path", DESIGN, "{method: lhs, points: 8, chunk_sise: 4}", "sweep.chunk_sise: unknown key 'chunk_sise' (did you mean 'chunk_size'?)"),
])
def test_bad_sweep_block(tmp_path, kind, design, sweep, expected):
    path = tmp_path / "s.yaml"
    path.write_text(BASE.format(kind=kind, design=design, sweep=sweep))
    with pytest.raises(StudyError) as err:
        load_study(path)
    assert len(err.value.messages) == 1
    assert expected in err.value.messages[0]
    assert err.value.messages[0].startswith(f"{path}:")


def test_a_reduced_sweep_of_1e9_designs_is_not_refused_for_memory(tmp_path):
    """Its memory does not grow with the designs (optim.sweep._reduce); the same count stored would be refused."""
    path = tmp_path / "s.yaml"
    path.write_text(BASE.format(kind="fixed_path", design=DESIGN, sweep="{method: sobol, points: 1000000000, store: reduced}"))
    assert load_study(path).block("sweep").points == 10**9
    path.write_text(BASE.format(kind="fixed_path", design=DESIGN, sweep="{method: sobol, points: 1000000000}"))
    with pytest.raises(StudyError) as err:
        load_study(path)
    assert len(err.value.messages) == 1 and "sweep" in err.value.messages[0]  # memory, or the stored count's limit
