"""Physical wear measures (friction work, per tyre, per kg of tread) against the same quantities
computed here from slip angles and forces, their optima against brute-force scans, and the tread
arithmetic by hand."""
import math
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest

from models.presets import heavy_passenger_vehicle_unequal
from models.route_wear import MG_PER_KJ
from optim import StudyError
from optim.analyses.bound._engine import solve_bound
from optim.core._design import vehicle_at
from optim.objectives import MEASURES, axle_values, axle_weights, weighted_values
from optim.pipeline import load_study
from optim.problem import build_problem
from optim.solvers._ipopt import solve
from optim.study import Objective

SPEEDS_KMH = [20, 40, 60, 80, 100]
RADIUS = 200.0
PHYSICAL = ["friction_work", "max_axle_friction_work", "max_tyre_friction_work", "tread_life"]


# The hand calculations here are the small-angle single track on a rigid body: the real-vehicle preset
# defaults to exact kinematics and the roll model, so the studies pin both.
SMALL_ANGLE_RIGID = {"preset": "heavy_passenger_vehicle_unequal", "kinematics": "small_angle", "load_transfer": "rigid"}


def study(measure, weights=None, wear=None, bounds=(0.3, 1.0)):
    data = {"study": "measures", "vehicle": dict(SMALL_ANGLE_RIGID),
            "maneuver": {"kind": "fixed_path", "radius": RADIUS, "speeds_kmh": SPEEDS_KMH},
            "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": list(bounds)}]},
            "objective": {"measure": measure, **({"speed_weights": weights} if weights else {})}}
    if wear is not None:
        data["wear"] = wear
    return load_study(data)


def slip_angles_by_hand(vehicle, speed, radius):
    """The steady state on the circle solved here: alpha_i = beta + x_i / R - s_i delta with
    sum C_i alpha_i = -M V^2 / R (F_i = -C_i alpha_i carries M a_y) and sum x_i C_i alpha_i = 0."""
    x = np.array([a.x for a in vehicle.axles])
    C = np.array([a.cornering_stiffness for a in vehicle.axles])
    s = np.array([a.steer for a in vehicle.axles])
    A = np.array([[C.sum(), -(C * s).sum()], [(x * C).sum(), -(x * C * s).sum()]])
    rhs = np.array([-vehicle.mass * speed**2 / radius - (C * x).sum() / radius, -(x * x * C).sum() / radius])
    beta, delta = np.linalg.solve(A, rhs)
    return beta + x / radius - s * delta


def measure_by_hand(vehicle, measure, weights, tread_kg):
    """Speed-weighted friction work -F alpha = C alpha^2 per axle, then the measure."""
    C = np.array([a.cornering_stiffness for a in vehicle.axles])
    n = np.array([a.tyres for a in vehicle.axles], float)
    work = sum(w * C * slip_angles_by_hand(vehicle, v / 3.6, RADIUS) ** 2 for v, w in zip(SPEEDS_KMH, weights))
    return {"friction_work": work.sum(), "max_axle_friction_work": work.max(),
            "max_tyre_friction_work": (work / n).max(), "tread_life": (work / n / tread_kg).max()}[measure]


def tread_kg_by_hand():
    # 315/80R22.5 file: width 0.315 m, unloaded radius 0.53775 m; 12 mm usable depth, 1150 kg/m^3:
    # 1150 x pi x 1.0755 x 0.315 x 0.012 = 14.686 kg per tyre
    return 1150 * math.pi * 1.0755 * 0.315 * 0.012


@pytest.mark.parametrize("measure", ["total", "max_axle", *PHYSICAL])
def test_a_measures_axle_weights_give_exactly_its_sums(measure):
    # the parametric NLP takes a measure's sums as weights on both families' sums (one nlpsol per NLP form):
    # with the measure's weights they must be its own sums to the last bit (x * 1 + y * 0 = x), on chosen
    # axles out of order, unequal tyres and tread masses, and numbers far apart in size
    objective = Objective(measure, axles=(3, 0, 2), speed_weights=(0.2, 0.5, 0.3), tyres=(2, 2, 4, 4),
                          tread_mass=(9.5, 9.5, 8.25, 8.25))
    rng = np.random.default_rng(3)
    wear, work = (ca.DM(rng.uniform(0.1, 1.0, (4, 3)) * scale) for scale in (1e6, 3e2))
    weights = axle_weights(measure, objective)
    assert weights.shape == (6,) and np.count_nonzero(weights[:3]) * np.count_nonzero(weights[3:]) == 0  # one family
    got = np.array(weighted_values(ca.DM(weights), wear, work, objective)).ravel()
    expected = np.array(axle_values(measure, wear, work, objective)).ravel()
    assert got.tolist() == expected.tolist()
    tyres, tread = np.array([2, 2, 4, 4.0]), np.array([9.5, 9.5, 8.25, 8.25])
    per = {"axle": 1.0, "tyre": 1 / tyres, "tread": 1 / (tyres * tread)}[MEASURES[measure].PER]
    index = MEASURES[measure].BASIS == "index"
    by_hand = (np.array(wear) if index else np.array(work) * np.reshape(per, (-1, 1))) @ [0.2, 0.5, 0.3]
    assert np.allclose(got, by_hand[[3, 0, 2]], rtol=1e-15)


def test_tread_mass_of_one_tyre_by_hand():
    st = study("tread_life")
    assert tread_kg_by_hand() == pytest.approx(14.6862, rel=1e-4)
    assert st.objective.tread_mass == pytest.approx((tread_kg_by_hand(),) * 4, rel=1e-12)
    assert st.objective.tyres == (2.0, 2.0, 4.0, 4.0)


def test_tread_life_arithmetic_by_hand():
    """life [km] = tread of one tyre / (its friction work per metre x coefficient) / 1000."""
    from models.route_wear import tread_life_km

    work_per_tyre = 1232.0  # J/m, speed-weighted sum as a per-metre rate
    k = 2.4  # mg/kJ
    km = tread_life_km(work_per_tyre * 1000.0, k, 1, 0.012, 0.315, 1.0755, 1150.0)
    # 14.686 kg / (1232 J/m x 2.4e-9 kg/J x 1000 m/km) = 4967 km
    assert float(km) == pytest.approx(tread_kg_by_hand() / (work_per_tyre * k * MG_PER_KJ * 1000.0), rel=1e-12)
    assert float(km) == pytest.approx(4967.0, rel=1e-3)


@pytest.mark.parametrize("measure", PHYSICAL)
def test_each_measure_against_slip_angles_and_forces(measure):
    weights = [1.0, 0.5, 2.0, 1.0, 0.25]
    st = study(measure, weights)
    pr = build_problem(st)
    for s2 in (0.3, 0.55, 0.69365, 0.85, 1.0):
        vehicle = vehicle_at(st.vehicle, st.variables, np.array([s2]))
        want = measure_by_hand(vehicle, measure, weights, tread_kg_by_hand())
        assert pr.objective_at([s2]) == pytest.approx(want, rel=1e-9)


def test_friction_work_optimum_is_kinematic_steering_for_equal_tandem_stiffness():
    """Physical friction work (not load-weighted): the optimum steers front2 in proportion to its distance
    from the rear tandem's centre, whatever the loads: (x2 - x_r) / (x1 - x_r)."""
    v = heavy_passenger_vehicle_unequal()
    x = [a.x for a in v.axles]
    kinematic = (x[1] - 0.5 * (x[2] + x[3])) / (x[0] - 0.5 * (x[2] + x[3]))
    res = solve(build_problem(study("friction_work")))
    assert res.success
    assert kinematic == pytest.approx(0.69365, abs=1e-5)
    assert res.x[0] == pytest.approx(kinematic, abs=1e-6)


@pytest.mark.parametrize("measure", ["tread_life", "max_tyre_friction_work"])
def test_tread_life_optimum_against_a_brute_force_scan(measure):
    st = study(measure)
    res = solve(build_problem(st))

    def f(s2):  # front2's steer gain typed over the study's axles, for the hand calculation
        axles = [SimpleNamespace(x=a.x, cornering_stiffness=a.cornering_stiffness, tyres=a.tyres,
                                 steer=s2 if a.name == "front2" else a.steer) for a in st.vehicle.axles]
        return measure_by_hand(SimpleNamespace(mass=st.vehicle.mass, axles=axles), measure, [1.0] * 5, tread_kg_by_hand())

    # A coarse scan (step 0.01) over the bounds, then the same 1e-4 step as a full fine scan in the coarse
    # minimum's bracket: the measure is a maximum of smooth per-axle works with one minimum over the bounds.
    coarse = np.linspace(0.3, 1.0, 71)
    c = int(np.argmin([f(s) for s in coarse]))
    grid = np.linspace(coarse[max(c - 1, 0)], coarse[min(c + 1, 70)], 201)
    values = np.array([f(s) for s in grid])
    k = int(np.argmin(values))
    assert 0 < k < len(grid) - 1  # inside the bracket, not at its edge
    assert res.success
    assert res.fun <= values[k] * (1 + 1e-9)
    assert res.x[0] == pytest.approx(grid[k], abs=2e-4)
    assert res.x[0] == pytest.approx(0.718, abs=1e-3)  # the per-tyre optimum of the unequal preset


@pytest.mark.parametrize("measure", ["friction_work", "tread_life"])
def test_bound_of_a_physical_measure_against_the_kkt_solution(measure):
    """Both front axles steered freely at each speed: the equality-constrained least squares solved here."""
    st = study(measure)
    sol = solve_bound(st.vehicle, st.maneuver, st.objective, steerable=[0, 1])
    v = st.vehicle
    x = np.array([a.x for a in v.axles])
    C = np.array([a.cornering_stiffness for a in v.axles])
    n = np.array([a.tyres for a in v.axles], float)
    c = C if measure == "friction_work" else C / n / tread_kg_by_hand()
    sums = np.zeros(4)
    for kmh in SPEEDS_KMH:
        V = kmh / 3.6
        G = np.array([[1, -1, 0], [1, 0, -1], [1, 0, 0], [1, 0, 0]], float)  # alpha = G (beta, d1, d2) + x / R
        a0 = x / RADIUS
        E = np.array([C @ G, (x * C) @ G])
        e = -np.array([C @ a0 + v.mass * V**2 / RADIUS, (x * C) @ a0])
        H = 2 * G.T @ np.diag(c) @ G
        K = np.block([[H, E.T], [E, np.zeros((2, 2))]])
        z = np.linalg.solve(K, np.concatenate([-2 * G.T @ (c * a0), e]))[:3]
        sums += c * (G @ z + a0) ** 2
    if measure == "friction_work":
        assert sol.fun == pytest.approx(sums.sum(), rel=1e-6)
    else:  # the worst axle: at most that of the least total, at least a quarter of the least total
        assert sums.sum() / 4 * (1 - 1e-6) <= sol.fun <= sums.max() * (1 + 1e-6)
        assert sol.fun <= build_problem(st).objective_at([0.718]) * (1 + 1e-9)


@pytest.mark.parametrize("measure", ["max_tyre_friction_work", "tread_life"])
def test_saturating_tyres_measure_is_minus_force_times_slip(measure):
    """Magic Formula tyres: the NLP (steady states as variables) and the graph give -F alpha from the outputs."""
    from models.steady_state import vehicle_outputs

    data = {"study": "mf", "vehicle": {"preset": "heavy_passenger_vehicle_unequal", "tyre_model": "magic_formula"},
            "maneuver": {"kind": "fixed_path", "radius": RADIUS, "speeds_kmh": SPEEDS_KMH},
            "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
            "objective": {"measure": measure}}
    st = load_study(data)
    pr = build_problem(st)
    n = np.array([a.tyres for a in st.vehicle.axles], float)
    div = n if measure == "max_tyre_friction_work" else n * tread_kg_by_hand()
    for s2 in (0.5, 0.8):
        veh = vehicle_at(st.vehicle, st.variables, np.array([s2]))
        o = vehicle_outputs(veh, "fixed_path", RADIUS, st.maneuver.speeds)
        work = (-o["lateral_forces"] * o["slip_angles"]).sum(axis=1)
        assert pr.objective_at([s2]) == pytest.approx((work / div).max(), rel=1e-9)
        assert float(pr.objective_function()(s2)) == pytest.approx((work / div).max(), rel=1e-7)
    res = solve(pr)
    grid = np.linspace(0.3, 1.0, 141)
    best = min(pr.objective_at([g]) for g in grid)
    assert res.success and res.fun <= best * (1 + 1e-9)


def per_axle_by_hand(vehicle, measure, weights):
    """Each axle's speed-weighted C alpha^2, per axle, per tyre or per kg of one tyre's tread."""
    C = np.array([a.cornering_stiffness for a in vehicle.axles])
    n = np.array([a.tyres for a in vehicle.axles], float)
    work = sum(w * C * slip_angles_by_hand(vehicle, v / 3.6, RADIUS) ** 2 for v, w in zip(SPEEDS_KMH, weights))
    return {"friction_work": work, "max_axle_friction_work": work, "max_tyre_friction_work": work / n,
            "tread_life": work / n / tread_kg_by_hand()}[measure]


@pytest.mark.parametrize("measure, output", [("friction_work", "friction_work"),
                                             ("max_tyre_friction_work", "friction_work_per_tyre"),
                                             ("tread_life", "friction_work_per_tread_kg")])
def test_sensitivity_outputs_each_axle_under_the_measure(measure, output):
    """The sensitivity's per-axle outputs are the measure's per-axle sums, not the Eq. 11 index."""
    from optim.analyses.sensitivity import _engine as sens

    weights = [1.0, 0.5, 2.0, 1.0, 0.25]
    st = study(measure, weights)
    model = sens.build_model(st, sens.parameters(st))
    y = np.asarray(model(model.nominal[None, :]), float).ravel()
    assert model.output_names[1:] == [f"{output}[{a.name}]" for a in st.vehicle.axles]
    np.testing.assert_allclose(y[1:], per_axle_by_hand(st.vehicle, measure, weights), rtol=1e-9)
    assert y[0] == pytest.approx(measure_by_hand(st.vehicle, measure, weights, tread_kg_by_hand()), rel=1e-9)


@pytest.mark.parametrize("measure, unit", [("max_tyre_friction_work", "J/m"), ("tread_life", "J/(m kg)"),
                                           ("max_axle", "N m")])
def test_compare_page_per_axle_columns_under_the_measure(measure, unit):
    """The compare page's per-axle cells: C alpha^2 summed here (per tyre, per kg of tread) at the baseline and at
    another design; under the paper's index its Eq. 11 sums."""
    from optim import compare
    from optim.core._evaluate import evaluate_design
    from optim.core._optimize import baseline_of

    st = study(measure)
    results = baseline_of(st).to_dict()
    results["optimum"] = evaluate_design(build_problem(st), np.array([0.9]), friction=False)
    run = SimpleNamespace(results=results)
    base, got_unit = compare.axle_measure(run, "baseline")
    opt, _ = compare.axle_measure(run, "optimum")
    assert got_unit == unit
    if measure == "max_axle":
        assert base == results["baseline"]["axle_wear"] and opt == results["optimum"]["axle_wear"]
        return
    ones = [1.0] * 5
    np.testing.assert_allclose(base, per_axle_by_hand(st.vehicle, measure, ones), rtol=1e-9)
    designed = vehicle_at(st.vehicle, st.variables, np.array([0.9]))
    np.testing.assert_allclose(opt, per_axle_by_hand(designed, measure, ones), rtol=1e-9)
    html = compare.wear_table([run], ["measures"])
    assert f"{base[1]:.5g} &rarr; {opt[1]:.5g}" in html and unit in html


def test_compare_rows_per_axle_under_the_row_measure_and_first_tyres():
    """The report's compare table: under max_tyre_friction_work each axle's C alpha^2 per tyre summed here, at the
    original and at the row's optimum; the first tyres' life by hand (tread over the mean rate per metre x k)."""
    from optim.core._optimize import compare_section
    from optim.report import compare_table

    data = {"study": "rows", "vehicle": dict(SMALL_ANGLE_RIGID),
            "maneuver": {"kind": "fixed_path", "radius": RADIUS, "speeds_kmh": SPEEDS_KMH},
            "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
            "objective": {"measure": "max_axle"}, "wear": {},
            "compare": {"kinds": ["fixed_path"], "measures": ["max_tyre_friction_work"]}}
    st = load_study(data)
    row, = compare_section(st)
    ones = [1.0] * 5
    at_optimum = vehicle_at(st.vehicle, st.variables, np.array([row.design["steer[front2]"]]))
    base, opt = per_axle_by_hand(st.vehicle, row.measure, ones), per_axle_by_hand(at_optimum, row.measure, ones)
    assert row.axle_measure == "friction_work_per_tyre"
    np.testing.assert_allclose(row.axle_values_baseline, base, rtol=1e-9)
    np.testing.assert_allclose(row.axle_values, opt, rtol=1e-9)
    np.testing.assert_allclose(row.axle_change_percent, 100 * (opt / base - 1), rtol=1e-9)
    worst = int(np.argmax(opt))
    km = tread_kg_by_hand() / (opt[worst] / 5 * 2.4 * MG_PER_KJ * 1000.0)  # Cenek's median 2.4 mg/kJ, 5 speeds
    assert row.first_tyres["optimum"].axle == st.vehicle.axle_names[worst]
    assert row.first_tyres["optimum"].km == pytest.approx(km, rel=1e-9)
    table = compare_table(SimpleNamespace(vehicle=st.vehicle, compare=[row]))
    assert f"| `friction_work_per_tyre` | {row.axle_change_percent[0]:+.1f} %" in table
    assert f"{st.vehicle.axle_names[worst]} after {km:,.0f} km" in table


def test_wear_block_sets_tread_mass():
    st = study("tread_life", wear={"tyres": {"tread_depth": 0.015, "density": 1130.0}})
    assert st.objective.tread_mass[0] == pytest.approx(1130 * math.pi * 1.0755 * 0.315 * 0.015, rel=1e-12)


@pytest.mark.parametrize("abrasion, message", [
    ({"coefficient_mg_per_kJ": 20.0}, "outside its range 1.8-11.2"),
    ({"driving": "motorway", "coefficient_mg_per_kJ": 8.0}, "outside its range 1.8-6.1"),
    ({"coefficient_mg_per_kJ": 3.0, "low_mg_per_kJ": 4.0}, "outside its range 4-11.2"),
])
def test_coefficient_outside_its_range_is_refused(abrasion, message):
    with pytest.raises(StudyError) as exc:
        study("tread_life", wear={"abrasion": abrasion})
    assert any("wear.abrasion" in m and message in m for m in exc.value.messages), exc.value.messages


def test_report_leads_with_tread_life_per_axle(tmp_path):
    """The wear block's tread life at the baseline, by hand: tread of one tyre over its mean friction work per metre
    (the speed weights as shares of distance) times the coefficient; the first lines of the report name it."""
    import json

    from optim.pipeline import run

    data = {"study": "life", "vehicle": dict(SMALL_ANGLE_RIGID),
            "maneuver": {"kind": "fixed_path", "radius": RADIUS, "speeds_kmh": SPEEDS_KMH},
            "objective": {"measure": "tread_life"}, "wear": {"abrasion": {"driving": "motorway"}}}
    out = run(data, out=tmp_path / "run", figures=False)
    section = json.loads(out.results_json.read_text())["wear"]
    st = load_study(data)
    C = np.array([a.cornering_stiffness for a in st.vehicle.axles])
    n = np.array([a.tyres for a in st.vehicle.axles], float)
    work = sum(C * slip_angles_by_hand(st.vehicle, v / 3.6, RADIUS) ** 2 for v in SPEEDS_KMH) / len(SPEEDS_KMH)
    for coefficient, i in ((3.5, None), (6.1, 0), (1.8, 1)):  # central, short end, long end
        want = tread_kg_by_hand() / (work / n * coefficient * 1e-9 * 1000.0)
        got = [a["tread_life_km"] if i is None else a["tread_life_km_range"][i] for a in section["designs"]["baseline"]]
        np.testing.assert_allclose(got, want, rtol=1e-9)
    assert section["first_worn"]["baseline"]["axle"] == st.vehicle.axle_names[int(np.argmin(n / work))]
    lines = out.report.read_text().splitlines()
    assert lines[0] == "# Study `life`" and lines[2] == "## Tread life"
    assert "First tyres to replace" in lines[4] and "RIVM" in lines[4] and "passenger-car (C1)" in lines[4]


def test_paper_index_optimum_shortens_the_first_tyres_life():
    """The main study's max_axle optimum (steer both front axles alike, s_2 = 1.0) against the baseline: front2's
    friction work per tyre rises above front1's at the baseline, so the first tyres wear out about 19 % sooner."""
    st = study("max_axle")
    res = solve(build_problem(st))
    assert res.x[0] == pytest.approx(1.0, abs=1e-6)
    C = np.array([a.cornering_stiffness for a in st.vehicle.axles])
    n = np.array([a.tyres for a in st.vehicle.axles], float)

    def per_tyre(s2):
        v = vehicle_at(st.vehicle, st.variables, np.array([s2]))
        return sum(C * slip_angles_by_hand(v, kmh / 3.6, RADIUS) ** 2 for kmh in SPEEDS_KMH) / n

    base, opt = per_tyre(0.69365), per_tyre(1.0)
    assert base.argmax() == 0 and base[0] == pytest.approx(1232, rel=1e-3)  # front1, J/m summed over the five speeds
    assert opt.argmax() == 1 and opt[1] == pytest.approx(1526, rel=1e-3)  # front2
    assert 1 - base.max() / opt.max() == pytest.approx(0.193, abs=1e-3)  # life of the first tyres: 19.3 % shorter
