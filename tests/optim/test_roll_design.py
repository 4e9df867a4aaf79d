"""Roll stiffness as a design variable: the IPOPT optimum of the front share against a scan of
separately built vehicles, the held total of per-axle variables, exact derivatives against finite
differences, and bad input as one line naming the file, line and key."""
from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from models.presets import truck_8x4_laden
from models.roll import rollover, srt_expression, state
from models.steady_state import vehicle_outputs
from optim import StudyError
from optim.core._optimize import solve_local
from optim.pipeline import load_study
from optim.problem import problem_of

SPEED = 65 / 3.6  # m/s on the 100 m circle: 3.26 m/s^2, below the tandem's inner-wheel lift (0.41 g)
TOTAL = 2.2e6  # N m/rad: the preset's 0.3 + 0.3 + 0.8 + 0.8 MN m/rad

STUDY = """study: roll_design
vehicle:
  preset: truck_8x4_laden
  tyre_model: magic_formula
{vehicle}maneuver:
  kind: fixed_path
  radius: 100.0
  speeds_kmh: [65]
design:
  variables:
{variables}{constraints}"""


def study_file(tmp_path, variables, constraints="", vehicle=""):
    path = tmp_path / "s.yaml"
    path.write_text(STUDY.format(vehicle=vehicle, variables="".join(f"    - {v}\n" for v in variables),
                                 constraints=f"  constraints:\n{constraints}" if constraints else ""))
    return path


def with_stiffness(vehicle, K):
    """The vehicle with the axles' roll stiffness set directly (the roll model's constants, no design column)."""
    return replace(vehicle, axles=tuple(replace(a, roll_stiffness=float(k)) for a, k in zip(vehicle.axles, K)))


def total_wear(vehicle) -> float:
    """The study's objective (total Eq. 11 wear at the one speed) of a vehicle built on its own."""
    return float(vehicle_outputs(vehicle, "fixed_path", 100.0, [SPEED])["wear"].sum())


@pytest.fixture(scope="module")
def share(tmp_path_factory):
    path = study_file(tmp_path_factory.mktemp("share"), ["{name: roll_stiffness_front_share, bounds: [0.15, 0.85]}"])
    problem = problem_of(load_study(path))
    return problem, solve_local(problem, problem.x0)


def test_front_share_optimum_is_the_least_wear_of_a_scan_of_separately_built_vehicles(share):
    problem, result = share
    assert result.success
    s_opt = float(result.x[0])
    vehicle = problem.study.vehicle
    # each point: the steered axles carry s of the total, the tandem the rest, evenly (the preset's ratios)
    grid = s_opt + np.array([-0.03, 0.0, 0.03])
    wear = np.array([total_wear(with_stiffness(vehicle, [s * TOTAL / 2] * 2 + [(1 - s) * TOTAL / 2] * 2)) for s in grid])
    assert wear[1] == pytest.approx(float(result.fun), rel=1e-9)  # the optimum's objective is that vehicle's wear
    assert np.argmin(wear) == 1
    a, b, _ = np.polyfit(grid - s_opt, wear, 2)  # the scan's own minimum, between its points (a parabola's vertex)
    assert a > 0 and abs(-b / (2 * a)) < 0.004


def test_objective_derivative_in_the_front_share_matches_finite_differences(share):
    problem, result = share
    d = problem.d
    f = ca.Function("f", [d], [problem.objective_expr, ca.jacobian(problem.objective_expr, d)])
    s, h = 0.35, 1e-5  # away from the optimum, where the slope is not 0
    fd = (problem.objective_at(np.array([s + h])) - problem.objective_at(np.array([s - h]))) / (2 * h)
    assert float(f(s)[1]) == pytest.approx(fd, rel=1e-5)
    assert float(f(s)[0]) == pytest.approx(problem.objective_at(np.array([s])), rel=1e-12)


def test_per_axle_roll_stiffness_holds_the_total_and_the_srt(tmp_path):
    axles = ("front1", "front2", "rear1", "rear2")
    path = study_file(tmp_path, [f"{{name: roll_stiffness, axle: {a}, bounds: [1.0e5, 1.2e6]}}" for a in axles],
                      f"    - {{metric: roll_stiffness_total, min: {TOTAL}, max: {TOTAL}}}\n    - {{metric: srt, min: 0.45}}\n")
    problem = problem_of(load_study(path))
    result = solve_local(problem, problem.x0)
    assert result.success
    K = np.asarray(result.x, float)
    assert K.sum() == pytest.approx(TOTAL, rel=1e-7)
    v = problem.study.vehicle
    srt = rollover([a.load for a in v.axles], v.mass, replace(v.roll_setup(), roll_stiffness=tuple(K))).srt_g
    assert srt >= 0.45 - 1e-7
    assert float(result.fun) == pytest.approx(total_wear(with_stiffness(v, K)), rel=1e-9)


def test_transfer_roll_angle_and_srt_derivatives_in_roll_stiffness_match_finite_differences():
    v = truck_8x4_laden()
    roll = v.roll_setup()
    loads = [a.load for a in v.axles]
    K = ca.SX.sym("K", 4)
    K0 = np.array([2.6e5, 3.4e5, 7.5e5, 8.5e5])  # the tandem's and the steered pair's ties broken
    for a_y in (2.0, 4.5):  # before any lift, and past the tandem's lift
        transfer, phi, _ = state(ca.DM(loads), v.mass, a_y, roll, K)
        f = ca.Function("f", [K], [ca.jacobian(ca.vertcat(transfer, phi), K)])
        J = np.array(f(K0))
        for k in range(4):
            h = np.zeros(4)
            h[k] = 10.0

            def at(Kx):  # the roll model's constants: a RollSetup of its own
                t, p, _ = state(ca.DM(loads), v.mass, a_y, replace(roll, roll_stiffness=tuple(Kx)))
                return np.append(np.array(ca.DM(t)).ravel(), float(p))
            np.testing.assert_allclose(J[:, k], (at(K0 + h) - at(K0 - h)) / 20.0, rtol=1e-5, atol=1e-12)
    grad = np.array(ca.Function("g", [K], [ca.jacobian(srt_expression(ca.DM(loads), v.mass, roll, K), K)])(K0)).ravel()
    for k in range(4):  # against the staged numpy solve
        h = np.zeros(4)
        h[k] = 10.0
        up, down = (rollover(loads, v.mass, replace(roll, roll_stiffness=tuple(K0 + s * h))).lateral_acceleration for s in (1, -1))
        assert grad[k] == pytest.approx((up - down) / 20.0, rel=1e-5)


@pytest.mark.parametrize("variables, constraints, vehicle, key, needle", [
    (["{name: roll_stiffness, axle: rear1, bounds: [-1.0e5, 9.0e5]}"], "", "", "design.variables[0]", "roll_stiffness"),
    (["{name: roll_stiffness, axle: rear1, bounds: [1.0e5, 9.0e5]}"], "", "  load_transfer: rigid\n",
     "design.variables[0].name", "needs the static roll model"),
    (["{name: roll_stiffness, axle: rear3, bounds: [1.0e5, 9.0e5]}"], "", "", "design.variables[0].axle", "rear3"),
    (["{name: roll_stiffness_front_share, bounds: [0.2, 1.0]}"], "", "", "design.variables[0].bounds", "strictly inside (0, 1)"),
    ([f"{{name: roll_stiffness, axle: {a}, bounds: [1.0e4, 9.0e5]}}" for a in ("front1", "front2", "rear1", "rear2")], "", "",
     "design.variables[0].bounds", "cannot hold the sprung mass upright"),
    (["{name: steer, axle: front2, bounds: [0.3, 1.0]}"], "    - {metric: roll_stiffness_total, max: 2.2e6}\n",
     "  load_transfer: rigid\n", "design.constraints[0].metric", "needs the static roll model"),
], ids=["negative-bound", "rigid-model", "no-such-axle", "share-reaches-1", "too-soft-to-stand", "total-on-rigid"])
def test_bad_roll_design_input_is_one_line_naming_file_line_and_key(tmp_path, variables, constraints, vehicle, key, needle):
    path = study_file(tmp_path, variables, constraints, vehicle)
    with pytest.raises(StudyError) as exc:
        load_study(path)
    text = str(exc.value)
    assert len(text.strip().splitlines()) == 1 and str(path) in text and key in text and needle in text, text


def test_each_variant_has_its_own_srt_against_an_independent_solve():
    from optim.stages._variants import modified_vehicle, rollover_of
    from tests.models.test_roll_range import srt_by_bisection

    base = truck_8x4_laden()
    for K in ((6.0e5, 6.0e5, 5.0e5, 5.0e5), (1.5e5, 1.5e5, 9.5e5, 9.5e5)):  # the shipped variants' splits
        v = modified_vehicle(base, [{"name": "roll_stiffness", "axle": n, "value": k} for n, k in zip(base.axle_names, K)])
        r = rollover_of(v)["rollover"]
        assert r["srt"] == pytest.approx(srt_by_bisection(v, exact=False), rel=1e-9)
        assert r["roll_angle_within_range"] == (abs(r["roll_angle_at_srt"]) <= 0.15)
    assert rollover_of(replace(base, load_transfer="rigid")) == {}  # a rigid body: no roll model, no SRT
