"""Sweep rows against the per-point path (``optim.core._evaluate.evaluate_design`` of a study, numpy
eigenvalues of the state matrix) on random rows, for both evaluation backends."""
import numpy as np
import pytest

from models.handling import eigenvalues
from optim.core._design import vehicle_at
from optim.core._evaluate import evaluate_design
from optim.pipeline import load_study
from optim.problem import build_problem
from optim.sweep._model import SweepModel
from optim.sweep._sampling import samples

HEAVY = """
study: sweep_test
vehicle: {{preset: heavy_passenger_vehicle}}
maneuver: {{kind: fixed_path, radius: {radius}, speeds_kmh: [20, 50, 80, 100]}}
design:
  variables:
    - {{name: steer, axle: front2, bounds: [0.3, 1.0]}}
    - {{name: Ld, bounds: [1.5, 2.5]}}
    - {{name: Lt, bounds: [1.1, 2.0]}}
    - {{name: cornering_stiffness, axle: front1, bounds: [280000.0, 460000.0]}}
  constraints:
    - {{metric: understeer_gradient, max_rel_change: 0.25}}
objective: {{measure: {measure}, speed_weights: [1, 2, 0.5, 1]}}
"""


def study_at(tmp_path, radius, measure="max_axle"):
    path = tmp_path / f"s{radius}_{measure}.yaml"
    path.write_text(HEAVY.format(radius=radius, measure=measure))
    return load_study(path)


@pytest.mark.parametrize("backend", ["c", "casadi"])
@pytest.mark.parametrize("measure", ["max_axle", "total"])
def test_rows_equal_point_by_point_evaluation(tmp_path, backend, measure):
    radii = [150.0, 300.0]
    study = study_at(tmp_path, radii[0], measure)
    model = SweepModel.from_study(study, radii, backend)
    D = samples("lhs", [v.bounds for v in study.variables], points=300, seed=5)
    rows = model.rows(1000, D)  # global indices 1000..1299
    n_rows = 300 * len(radii) * len(study.maneuver.speeds)
    assert all(len(v) == n_rows for v in rows.values()) and list(rows) == model.columns()
    rng = np.random.default_rng(0)
    problems = {radii[0]: build_problem(study), radii[1]: build_problem(study_at(tmp_path, radii[1], measure))}
    names = study.vehicle.axle_names
    # the feasibility band's centre: the baseline's understeer gradient (on the study's own radius)
    k0 = evaluate_design(problems[radii[0]], problems[radii[0]].baseline, friction=False)["handling"]["understeer_gradient"]
    for row in rng.choice(n_rows, 12, replace=False):
        i = rows["design_index"][row] - 1000
        d = D[i]
        assert [rows[v.label][row] for v in study.variables] == pytest.approx(d, rel=0, abs=0)
        k = study.maneuver.speeds.index(rows["speed"][row])
        ref = evaluate_design(problems[rows["radius"][row]], d, friction=False)  # the fields the rows hold
        for a, name in enumerate(names):
            assert rows[f"wear_{name}"][row] == pytest.approx(ref["wear"][k][a], rel=1e-12)
        for key in ("steer", "beta", "yaw_rate", "lateral_acceleration"):
            assert rows[key][row] == pytest.approx(ref[key][k], rel=1e-12)
        assert rows["objective"][row] == pytest.approx(ref["objective"], rel=1e-12)
        h = ref["handling"]
        assert rows["understeer_gradient"][row] == pytest.approx(h["understeer_gradient"], rel=1e-10)
        assert rows["equivalent_wheelbase"][row] == pytest.approx(h["equivalent_wheelbase"], rel=1e-10)
        assert rows["yaw_rate_gain"][row] == pytest.approx(h["yaw_rate_gain"][k], rel=1e-10)
        # feasible: steady everywhere and understeer gradient within 25 % of the baseline's
        inside = abs(h["understeer_gradient"] - k0) <= 0.25 * abs(k0) + 1e-15
        stable = all(np.all(np.real(eigenvalues(vehicle_at(study.vehicle, study.variables, d).params(), v)) < 0)
                     for v in study.maneuver.speeds)
        assert rows["feasible"][row] == (inside and stable)
    # over every design: feasible exactly where the gradient is inside the band and all speeds are steady
    ug = rows["understeer_gradient"].reshape(-1, len(study.maneuver.speeds))
    steady = rows["steady_state"].reshape(-1, len(study.maneuver.speeds)).all(axis=1)
    band = np.abs(ug[:, 0] - k0) <= 0.25 * abs(k0) * (1 + 1e-12)
    feasible = rows["feasible"].reshape(-1, len(study.maneuver.speeds))[:, 0]
    assert 0 < feasible.sum() < len(feasible)
    assert np.array_equal(feasible, band & steady)


def test_steady_state_flag_matches_the_eigenvalues(tmp_path):
    """A two-axle vehicle made oversteering by a weak rear axle loses its steady state above the
    critical speed: the flag must say so exactly where A has an eigenvalue with Re >= 0."""
    path = tmp_path / "over.yaml"
    path.write_text("""
study: oversteer
vehicle: {preset: light_commercial_vehicle}
maneuver: {kind: step_steer, steer_deg: 0.1, speeds_kmh: [40, 80, 120, 160]}
design:
  variables:
    - {name: cornering_stiffness, axle: rear, bounds: [40000.0, 200000.0]}
""")
    study = load_study(path)
    model = SweepModel.from_study(study, backend="c")
    D = samples("grid", [v.bounds for v in study.variables], levels=41)
    rows = model.rows(0, D)
    assert 0 < rows["steady_state"].sum() < len(rows["steady_state"])  # both cases occur
    for row in range(len(rows["speed"])):
        p = vehicle_at(study.vehicle, study.variables, [rows["cornering_stiffness[rear]"][row]]).params()
        stable = np.all(np.real(eigenvalues(p, rows["speed"][row])) < 0)
        # near the critical speed the yaw gain, and so the tyres' demand, grows without bound: the
        # preset's friction check (mu = PDY1) then refuses the point too, with its own reason
        within_friction = rows["friction_utilisation"][row] <= 1.0
        assert rows["steady_state"][row] == (stable and within_friction)
        if stable and not within_friction:
            assert "friction" in rows["steady_state_reason"][row]
