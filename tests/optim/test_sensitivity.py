"""Sensitivity engine against independent references.

- local elasticities: central finite differences of the objective and each
  axle's wear, with the perturbed vehicle evaluated through the core path
  (``optim.problem.build_problem`` + ``optim.core._evaluate.evaluate_design``) and
  the loads re-derived by solving the equilibrium least-squares problem's KKT
  system with numpy (not ``redistribute_loads``);
- closed forms of the 2-axle vehicle: W_r = Ab S (F_N,r/F_N0) F_r^2 / C_r with
  F_r = M a_y a / L and a_y = V^2 delta / (L + K V^2) (step steer) or V^2/R
  (fixed path), K = (M/L)(b/C_f - a/C_r) typed in by hand;
- one-at-a-time: separate core evaluations of the moved vehicles;
- Sobol: the Ishigami function's analytic indices through the same
  ``sobol_indices`` the model uses, and on the model a parameter that cannot
  act (yaw inertia, steady state) gets exactly 0.
"""
from dataclasses import replace

import numpy as np
import pytest

from models.vehicle import GRAVITY
from optim import Caches, StudyError
from optim.analyses.sensitivity import _engine as sens
from optim.core._evaluate import evaluate_design
from optim.pipeline import load_study
from optim.problem import build_problem
from tests.optim.clock import Ticking
from tests.optim.placeholder_figures import placeholder_figures

HEAVY = """
study: heavy_sens
vehicle: {preset: heavy_passenger_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
    - {name: Ld, bounds: [1.5, 2.3]}
    - {name: Lt, bounds: [1.1, 1.7]}
objective: {measure: max_axle, speed_weights: [1.0, 2.0, 0.5]}
"""


def study_from(tmp_path, text, name="s.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return load_study(path)


@pytest.fixture(scope="module")
def heavy(tmp_path_factory):
    """The four-axle study, loaded once: the tests only read it."""
    return study_from(tmp_path_factory.mktemp("heavy"), HEAVY)


@pytest.fixture(scope="module")
def heavy_model(heavy):
    """Its sensitivity model on the default parameters, built once for the Sobol tests."""
    return sens.build_model(heavy, sens.parameters(heavy))


@pytest.fixture(scope="module")
def core_caches():
    """One owner for the core evaluations of the moved vehicles: they differ only in numbers, so they share
    one problem graph (the engine's own reuse, tested in tests/optim/solvers/test_ipopt_reuse.py); the
    sensitivity model under test is built without it."""
    return Caches()


def two_axle(tmp_path, kind, speed_kmh, extra=""):
    value = "steer_deg: 1.0" if kind == "step_steer" else "radius: 80.0"
    return study_from(tmp_path, f"""
study: lcv_sens
vehicle: {{preset: light_commercial_vehicle}}
maneuver: {{kind: {kind}, {value}, speeds_kmh: [{speed_kmh}], distance: 3.0, abrasion: 0.7}}
{extra}
""")


# ---------------------------------------------------------------- independent evaluation
def kkt_loads(mass, x, load_ref):
    """argmin sum(((F - F_ref)/F_ref)^2) s.t. sum F = M g, sum x F = 0, from the KKT system."""
    x, load_ref = np.asarray(x, float), np.asarray(load_ref, float)
    n = len(x)
    E = np.vstack([np.ones(n), x])
    K = np.zeros((n + 2, n + 2))
    K[:n, :n] = np.diag(2 / load_ref**2)
    K[:n, n:] = E.T
    K[n:, :n] = E
    rhs = np.concatenate([2 / load_ref, [mass * GRAVITY, 0.0]])
    return np.linalg.solve(K, rhs)[:n]


def core_outputs(study, label, value, caches):
    """(objective, per-axle wear sums) of ``study`` with parameter ``label`` set to ``value``, via the core path
    (its problems owned by ``caches``)."""
    v = study.vehicle
    cols = {k: [getattr(a, k) for a in v.axles] for k in ("x", "cornering_stiffness", "steer", "load")}
    mass, inertia = v.mass, v.yaw_inertia
    design = {var.label for var in study.variables}
    maneuver = study.maneuver
    if "[" in label and label not in design:
        group, axle = label[:-1].split("[")
        cols[group][v.index(axle)] = value
    elif label == "mass":
        mass = value
    elif label == "yaw_inertia":
        inertia = value
    elif label in ("radius", "steer_input"):
        maneuver = replace(maneuver, **{"radius" if label == "radius" else "steer": value})
    elif label in ("abrasion", "distance"):
        maneuver = replace(maneuver, **{label: value})
    cols["load"] = kkt_loads(mass, cols["x"], cols["load"]).tolist()
    vehicle = replace(v, mass=mass, yaw_inertia=inertia, reference_load=v.resolved_reference_load).with_axles(**cols)
    moved = replace(study, vehicle=vehicle, maneuver=maneuver)
    problem = build_problem(moved, caches=caches)
    d = problem.baseline.copy()
    for j, var in enumerate(study.variables):
        if var.label == label:  # a design variable (Ld, Lt, or an axle's steer gain)
            d[j] = value
    res = evaluate_design(problem, d, friction=False)  # wear and objective only
    return np.array([res["objective"]] + list(res["axle_wear"]))


# ---------------------------------------------------------------- local
def test_local_elasticities_match_central_differences(heavy, core_caches):
    study = heavy
    params = sens.parameters(study, "all", True)
    labels = [p.label for p in params]
    assert {"Ld", "Lt", "steer[rear1]", "load[rear2]", "radius", "abrasion"} <= set(labels)
    assert labels.count("steer[front2]") == 1  # the design variable is the axle's own parameter
    model = sens.build_model(study, params)
    loc = sens.local(model)
    y0 = core_outputs(study, "mass", study.vehicle.mass, core_caches)
    np.testing.assert_allclose(loc["value"], y0, rtol=1e-12)
    h = 1e-5
    for k, p in enumerate(params):
        step = h * (abs(p.nominal) if p.nominal else 1.0)
        fd = (core_outputs(study, p.label, p.nominal + step, core_caches) - core_outputs(study, p.label, p.nominal - step, core_caches)) / (2 * step)
        for i, name in enumerate(model.output_names):
            assert loc["derivative"][name][k] == pytest.approx(fd[i], rel=1e-5, abs=1e-7 * abs(y0[i]) / (abs(p.nominal) or 1.0)), (p.label, name)
            if p.nominal:
                assert loc["elasticity"][name][k] == pytest.approx(p.nominal * fd[i] / y0[i], rel=1e-5, abs=1e-7)
            else:
                assert loc["elasticity"][name][k] is None


@pytest.mark.parametrize("speed_kmh", [5, 40, 90])
def test_two_axle_step_steer_closed_form_elasticities(tmp_path, speed_kmh):
    study = two_axle(tmp_path, "step_steer", speed_kmh)
    v = study.vehicle
    M, a, b = v.mass, v.axles[0].x, -v.axles[1].x
    Cf, Cr = v.axles[0].cornering_stiffness, v.axles[1].cornering_stiffness
    L, V = a + b, speed_kmh / 3.6
    K = M / L * (b / Cf - a / Cr)
    loc = sens.local(sens.build_model(study, sens.parameters(study, maneuver=True)))
    e = dict(zip(loc["parameters"], loc["elasticity"]["wear[rear]"]))
    assert e["cornering_stiffness[rear]"] == pytest.approx(-1 - 2 * V**2 * M * a / (L * Cr * (L + K * V**2)), rel=1e-9)
    assert e["cornering_stiffness[front]"] == pytest.approx(2 * V**2 * M * b / (L * Cf * (L + K * V**2)), rel=1e-9, abs=1e-12)
    for out in loc["outputs"]:
        e = dict(zip(loc["parameters"], loc["elasticity"][out]))
        assert e["abrasion"] == pytest.approx(1.0, abs=1e-12)
        assert e["distance"] == pytest.approx(1.0, abs=1e-12)
        assert e["steer_input"] == pytest.approx(2.0, abs=1e-9)  # W ~ delta^2
        assert e["steer[front]"] == pytest.approx(2.0, abs=1e-9)  # scaling the only steer gain = scaling delta
        assert e["yaw_inertia"] == pytest.approx(0.0, abs=1e-12)
        assert e["load[front]"] == pytest.approx(0.0, abs=1e-9)  # two axles: statics fixes the loads
    if speed_kmh == 5:
        assert dict(zip(loc["parameters"], loc["elasticity"]["wear[rear]"]))["cornering_stiffness[rear]"] == pytest.approx(-1, abs=0.02)  # -> -1 as V -> 0


@pytest.mark.parametrize("speed_kmh", [20, 70])
def test_two_axle_fixed_path_closed_form_elasticities(tmp_path, speed_kmh):
    """W_r = Ab S g M^3 V^4 a^3 / (F_N0 R^2 L^3 C_r): exact power laws at every speed."""
    study = two_axle(tmp_path, "fixed_path", speed_kmh)
    loc = sens.local(sens.build_model(study, sens.parameters(study, maneuver=True)))
    e = dict(zip(loc["parameters"], loc["elasticity"]["wear[rear]"]))
    expected = {"cornering_stiffness[rear]": -1, "cornering_stiffness[front]": 0, "mass": 3, "radius": -2,
                "yaw_inertia": 0, "abrasion": 1, "distance": 1, "steer[front]": 0, "load[rear]": 0}
    for label, value in expected.items():
        assert e[label] == pytest.approx(value, abs=1e-9), label
    v = study.vehicle
    M, a, b = v.mass, v.axles[0].x, -v.axles[1].x
    V, R = speed_kmh / 3.6, 80.0
    W = 0.7 * 3.0 * (M * GRAVITY * a / (a + b)) / v.resolved_reference_load * (M * V**2 / R * a / (a + b)) ** 2 / v.axles[1].cornering_stiffness
    assert loc["value"][2] == pytest.approx(W, rel=1e-9)


def test_euler_identities_of_the_four_axle_vehicle(heavy):
    """Scaling every C_i and M by the same factor leaves the steady state alone and scales loads: sum of those elasticities = 2."""
    study = heavy
    params = sens.parameters(study, "all")
    loc = sens.local(sens.build_model(study, params))
    for out in loc["outputs"]:
        e = dict(zip(loc["parameters"], loc["elasticity"][out]))
        total = sum(e[f"cornering_stiffness[{n}]"] for n in study.vehicle.axle_names) + e["mass"]
        assert total == pytest.approx(2.0, abs=1e-9)
        # fixed path: scaling every steer gain only rescales the steering input
        assert sum(e[f"steer[{n}]"] or 0 for n in study.vehicle.axle_names) == pytest.approx(0.0, abs=1e-9)


# ---------------------------------------------------------------- one at a time
def test_one_at_a_time_matches_separate_evaluations(heavy, core_caches):
    study = heavy
    params = sens.parameters(study, "all")
    model = sens.build_model(study, params)
    oat = sens.one_at_a_time(model, [-20, 10])
    assert set(oat["skipped"]) == {"steer[rear1]", "steer[rear2]"}
    y0 = core_outputs(study, "mass", study.vehicle.mass, core_caches)
    nominal = {p.label: p.nominal for p in params}
    for k, label in enumerate(oat["parameters"]):
        for j, pct in enumerate(oat["percents"]):
            y = core_outputs(study, label, nominal[label] * (1 + pct / 100), core_caches)
            for i, name in enumerate(model.output_names):
                assert oat["change_percent"][name][k][j] == pytest.approx(100 * (y[i] / y0[i] - 1), abs=1e-8), (label, pct, name)
            assert oat["exists"][k][j]


# ---------------------------------------------------------------- Sobol
def ishigami(X, a=7.0, b=0.1):
    return np.sin(X[:, 0]) + a * np.sin(X[:, 1]) ** 2 + b * X[:, 2] ** 4 * np.sin(X[:, 0])


def test_sobol_indices_of_the_ishigami_function():
    res = sens.sobol_indices(ishigami, ["x1", "x2", "x3"], [[-np.pi, np.pi]] * 3, samples=8192, seed=3,
                             output_names=["y"])
    ind = res["indices"]["y"]
    assert res["evaluations"] == 8192 * 5
    for key, exact in (("S1", [0.3139, 0.4424, 0.0]), ("ST", [0.5576, 0.4424, 0.2437])):
        got, conf = np.array(ind[key]), np.array(ind[f"{key}_conf"])
        np.testing.assert_allclose(got, exact, atol=0.02)
        assert np.all(np.abs(got - exact) <= np.maximum(3 * conf, 0.01)), (key, got, conf)


def test_sobol_on_the_model(heavy_model):
    model = heavy_model
    res = sens.sobol(model, samples=1024, seed=2, bounds_percent=10)
    k_inertia = model.labels.index("yaw_inertia")
    k_mass = model.labels.index("mass")
    for _name, ind in res["indices"].items():
        S1, S1c, ST, STc = (np.array(ind[k]) for k in ("S1", "S1_conf", "ST", "ST_conf"))
        # in [0, 1] up to twice the 95 % interval: with 18 indices x 5 outputs, some fall outside 1x by chance
        S1c, STc = 2 * S1c, 2 * STc
        assert np.all(S1 >= -S1c - 1e-12) and np.all(S1 <= 1 + S1c)
        assert np.all(ST >= -STc - 1e-12) and np.all(ST <= 1 + STc)
        assert np.all(ST >= S1 - S1c - STc)  # the total index includes the first-order one
        assert S1[k_inertia] == pytest.approx(0, abs=1e-12) and ST[k_inertia] == pytest.approx(0, abs=1e-12)
        assert ST[k_mass] == max(ST)  # wear ~ M^3 dominates +/-10 % of everything
    q0 = model.nominal
    np.testing.assert_allclose(res["bounds"], np.c_[q0 - 0.1 * abs(q0), q0 + 0.1 * abs(q0)], rtol=1e-12)


def test_sobol_refuses_points_without_steady_state(heavy_model):
    model = heavy_model
    with pytest.raises(sens.NoSteadyState):
        sens.sobol(model, samples=128, seed=1, bounds_percent=60)


# ---------------------------------------------------------------- study file and stage
@pytest.mark.parametrize("block, key", [
    ("{sobol: {samples: 1000}}", "sensitivity.sobol.samples: 1000 is not a power of 2"),
    ("{parameters: [mass, wheelbase]}", "sensitivity.parameters: unknown parameter 'wheelbase'"),
    ("{steer: all, sobol: {samples: 64}}", "sensitivity.sobol.bounds: 'steer[rear]' is 0 in the study"),
    ("{sobol: {bounds: {radius: [50, 60]}}}", "sensitivity.sobol.bounds.radius: unknown parameter 'radius' (enable it with"),
    ("{one_at_a_time: [0, 10]}", "sensitivity.one_at_a_time[0]: 0.0 % must be non-zero"),
    ("{sobol: {sample: 64}}", "sensitivity.sobol.sample: unknown key 'sample' (did you mean 'samples'?)"),
])
def test_bad_sensitivity_blocks_are_one_line_errors(tmp_path, block, key):
    with pytest.raises(StudyError) as err:
        two_axle(tmp_path, "fixed_path", 40, f"sensitivity: {block}")
    assert any(key in m for m in err.value.messages), err.value.messages
    assert all("\n" not in m for m in err.value.messages)


def test_stage_writes_sections_and_figures(tmp_path):
    from optim import run

    study_path = tmp_path / "s.yaml"
    study_path.write_text("""
study: lcv_stage
vehicle: {preset: light_commercial_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [30, 60]}
sensitivity: {one_at_a_time: [-10, 10], sobol: {samples: 64, bounds_percent: 10}}
""")
    # the figures as placeholders: the stage asks for each by name and the run writes it; matplotlib draws them
    # in the sweep study's shared run (``sweep_run``: the PNGs in tests/optim/web/test_report.py, the pages in
    # tests/optim/web/test_browser.py)
    with placeholder_figures():
        out = run(study_path, tmp_path / "out").out
    import json

    res = json.loads((out / "results.json").read_text())["sensitivity"]
    assert set(res) >= {"local", "one_at_a_time", "sobol", "parameters"}
    for name in ("sensitivity_tornado.png", "sensitivity_one_at_a_time.png", "sensitivity_sobol.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (out / "report.md").read_text()
    assert "### Local elasticities" in report and "### Sobol indices" in report


def test_sobol_on_the_model_matches_the_two_axle_power_law(tmp_path):
    """Fixed path, two axles: W_r = c M^3 / C_r, so with M and C_r independent uniforms the
    indices follow from the moments E[M^3], E[M^6], E[1/C_r], E[1/C_r^2] in closed form."""
    study = two_axle(tmp_path, "fixed_path", 50)
    params = sens.parameters(study, only=["mass", "cornering_stiffness[rear]"])
    model = sens.build_model(study, params)
    (m0, m1), (c0, c1) = (2000.0, 2700.0), (1.2e5, 1.9e5)
    res = sens.sobol(model, samples=4096, seed=5, bounds={"mass": [m0, m1], "cornering_stiffness[rear]": [c0, c1]})
    ind = res["indices"]["wear[rear]"]

    def power_mean(lo, hi, k):
        return (hi ** (k + 1) - lo ** (k + 1)) / ((k + 1) * (hi - lo))

    g1, g1s = power_mean(m0, m1, 3), power_mean(m0, m1, 6)
    g2, g2s = np.log(c1 / c0) / (c1 - c0), (1 / c0 - 1 / c1) / (c1 - c0)
    V = g1s * g2s - (g1 * g2) ** 2
    V1, V2 = (g1s - g1**2) * g2**2, (g2s - g2**2) * g1**2
    exact = {"S1": [V1 / V, V2 / V], "ST": [(V - V2) / V, (V - V1) / V]}
    for key, values in exact.items():
        got, conf = np.array(ind[key]), np.array(ind[f"{key}_conf"])
        assert np.all(np.abs(got - values) <= np.maximum(3 * conf, 0.01)), (key, got, values, conf)


def test_stage_refuses_sobol_bounds_without_steady_state(tmp_path):
    from optim.cli import run_main

    study_path = tmp_path / "s.yaml"
    study_path.write_text(HEAVY + "sensitivity: {sobol: {samples: 64, bounds_percent: 60}}\n")
    assert run_main([str(study_path), "--out", str(tmp_path / "out")]) == 2
    assert not (tmp_path / "out").exists()


def test_a_bad_design_axle_is_reported_once_not_as_a_crash(tmp_path):
    with pytest.raises(StudyError) as err:
        study_from(tmp_path, HEAVY.replace("axle: front2", "axle: nope") + "sensitivity: {}\n")
    assert len(err.value.messages) == 1 and "design.variables[0].axle: no axle 'nope'" in err.value.messages[0]


def test_sobol_stopped_at_its_limit_gives_salibs_indices_of_the_balanced_prefix_done():
    from SALib.analyze import sobol as sobol_analyze
    from SALib.sample import sobol as sobol_sample

    from optim.runtime._deadline import Deadline

    bounds = [[-np.pi, np.pi]] * 3
    res = sens.sobol_indices(ishigami, ["x1", "x2", "x3"], bounds, samples=4096, seed=3, output_names=["y"],
                             deadline=Deadline(1.5, Ticking()))
    per_block = sens.CHUNK // 5  # base samples of 5 rows per block: two blocks ran, 2 * 1638 of them
    assert 2 * per_block >= 2048 > per_block
    assert res["samples"] == 2048 and res["evaluations"] == 2048 * 5
    assert res["stopped"].to_dict() == {"timeout_s": 1.5, "done": 2048, "total": 4096, "unit": "base samples"}
    problem = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": bounds}
    X = sobol_sample.sample(problem, 4096, calc_second_order=False, seed=3)[:2048 * 5]
    ref = sobol_analyze.analyze(problem, ishigami(X), calc_second_order=False, num_resamples=100, seed=3)
    for key in ("S1", "S1_conf", "ST", "ST_conf"):
        assert res["indices"]["y"][key] == np.asarray(ref[key]).tolist()
    for key, exact in (("S1", [0.3139, 0.4424, 0.0]), ("ST", [0.5576, 0.4424, 0.2437])):
        got, conf = np.array(res["indices"]["y"][key]), np.array(res["indices"]["y"][f"{key}_conf"])
        assert np.all(np.abs(got - exact) <= np.maximum(3 * conf, 0.02)), (key, got, conf)


def test_a_limit_generous_or_never_reached_changes_no_index():
    from optim.runtime._deadline import Deadline

    kw = {"samples": 1024, "seed": 3, "output_names": ["y"]}
    free = sens.sobol_indices(ishigami, ["x1", "x2", "x3"], [[-np.pi, np.pi]] * 3, **kw)
    timed = sens.sobol_indices(ishigami, ["x1", "x2", "x3"], [[-np.pi, np.pi]] * 3, **kw, deadline=Deadline(1.5, Ticking()))
    assert free == timed and "stopped" not in timed  # one block: the first always runs


def test_the_stage_stopped_at_its_limit_equals_the_smaller_unlimited_sample(tmp_path, monkeypatch):
    import json

    from optim import run
    from optim.runtime import _deadline as deadline

    text = """
study: lcv_limit
vehicle: {preset: light_commercial_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [30, 60]}
sensitivity: {local: false, one_at_a_time: null, sobol: {samples: SAMPLES, bounds_percent: 10}TIMEOUT}
"""
    small, big = tmp_path / "small.yaml", tmp_path / "big.yaml"
    small.write_text(text.replace("SAMPLES", "1024").replace("TIMEOUT", ""))
    big.write_text(text.replace("SAMPLES", "2048").replace("TIMEOUT", ", timeout_s: 1.5"))
    options = {"figures": False, "progress": False}
    run(small, tmp_path / "small", options)
    monkeypatch.setattr(deadline, "now", Ticking())
    run(big, tmp_path / "big", options)

    def refuse(name):
        raise AssertionError(f"{name} in results.json")

    a, b = (json.loads((tmp_path / n / "results.json").read_text(), parse_constant=refuse)["sensitivity"]["sobol"]
            for n in ("small", "big"))
    n_rows = (len(a["parameters"]) + 2)
    assert 2 * (sens.CHUNK // n_rows) < 2048  # the limit ends the sample after two blocks
    assert b.pop("stopped") == {"timeout_s": 1.5, "done": 1024, "total": 2048, "unit": "base samples"}
    assert a == b
    report = (tmp_path / "big" / "report.md").read_text()
    assert "**Stopped at its time limit** (`timeout_s: 1.5`): the indices rest on 1024 of 2048 base samples (50 %)." in report


def test_two_track_design_variables_against_separately_built_evaluations():
    """Ackermann fraction and twin spacing as sensitivity parameters (two-track model): the exact
    derivatives of the objective are central differences of studies built with the moved values."""
    import copy

    base = {"study": "two_track_sens", "vehicle": {
        "mass": 7000.0, "yaw_inertia": 2.0e4, "model": "two_track", "kinematics": "exact", "axles": [
            {"name": "front", "x": 2.0, "cornering_stiffness": 1.5e5, "steer": 1.0, "track_width": 2.0, "ackermann": 0.5},
            {"name": "rear", "x": -2.0, "cornering_stiffness": 3.0e5, "tyres": 4, "track_width": 1.8,
             "twin_spacing": 0.35}]},
        "maneuver": {"kind": "fixed_path", "radius": 15.0, "speeds_kmh": [10.0]},
        "design": {"variables": [{"name": "ackermann", "axle": "front", "bounds": [0.0, 1.0]},
                                 {"name": "twin_spacing", "axle": "rear", "bounds": [0.2, 0.5]}]}}
    study = load_study({**base, "sensitivity": {"local": True}})
    params = sens.parameters(study, "nonzero", False, ["ackermann[front]", "twin_spacing[rear]"])
    derivative = sens.build_model(study, params).jacobian()[0]

    moved = Caches()  # the moved studies differ only in numbers: one problem graph for the four (built without the model's)

    def objective(ackermann, twin_spacing):
        data = copy.deepcopy(base)
        del data["design"]
        data["vehicle"]["axles"][0]["ackermann"] = ackermann
        data["vehicle"]["axles"][1]["twin_spacing"] = twin_spacing
        return float(build_problem(load_study(data), caches=moved).nominal["objective"])

    h = 1e-4
    fd = [(objective(0.5 + h, 0.35) - objective(0.5 - h, 0.35)) / (2 * h),
          (objective(0.5, 0.35 + h) - objective(0.5, 0.35 - h)) / (2 * h)]
    assert all(abs(d) > 1.0 for d in fd)  # both act on the objective
    np.testing.assert_allclose(derivative, fd, rtol=1e-6)
