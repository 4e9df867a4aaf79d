"""Newton-solved route stations at speed: every station's values are the robust homotopy's, whether the
fixed-step solve held there or the station fell back to the homotopy."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from models.route import stations_function
from optim.routes import _newton as newton
from tests.models.test_route_newton import KAPPA, SPEED, args_of, on_truck_tyres

KEYS = ("steer", "beta", "slip_angles", "lateral_forces", "longitudinal_forces", "lateral_work", "longitudinal_work",
        "wear")


def rows_of(kappa, speed):
    n = kappa.size
    return [kappa[None], speed[None], np.linspace(-1, 1, n)[None], np.full((1, n), 0.02), np.full((1, n), -0.03)]


def robust(vehicle, rows):
    f = stations_function(vehicle.n_axles, rows[0].shape[1], vehicle.tyre_setup())
    return {k: np.array(v) for k, v in zip(f.name_out(), f(*args_of(vehicle), *rows))}


def assert_same(got, ref):
    for key in KEYS:
        np.testing.assert_allclose(got[key], ref[key], rtol=1e-9, atol=1e-12 * np.abs(ref[key]).max(), err_msg=key)
    assert got["residual"].max() < 1e-12 and ref["residual"].max() < 1e-12


@pytest.mark.parametrize("steps", [newton.route_newton.STEPS, 1])
def test_station_values_are_the_homotopys_with_or_without_the_fallback(steps):
    """With the default steps every station holds; with one Newton step most fail the check and are solved
    again by the homotopy: either way the values are the homotopy's (crossfall, grade and acceleration too)."""
    vehicle = replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact")
    rows = rows_of(KAPPA, SPEED)
    got = newton.station_values(vehicle.tyre_setup(), vehicle.n_axles, args_of(vehicle), rows, compiled=False, steps=steps)
    assert_same(got, robust(vehicle, rows))
    curved = KAPPA != 0
    if steps == 1:
        assert not got["fast"][curved].any()
    else:
        assert got["fast"].all()


@pytest.mark.parametrize("model", ["single_track", "two_track"])
def test_flat_straights_take_the_zero_steady_state_and_equal_the_homotopy(model):
    """Stations on a flat straight (curvature and crossfall 0) between bends, accelerating, braking, up and down
    hill, are not Newton-solved: every output (the tractive force's work, zero slip) is the homotopy's."""
    vehicle = replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact")
    if model == "two_track":
        vehicle = replace(vehicle, model="two_track", axles=tuple(replace(a, track_width=2.0) for a in vehicle.axles))
    kappa = np.array([0.0, 1 / 40.0, 0.0, 0.0, -1 / 90.0, 0.0])
    speed = np.array([3.0, 8.0, 15.0, 20.0, 12.0, 0.0])
    n = kappa.size
    rows = [kappa[None], speed[None], np.linspace(-1.2, 0.8, n)[None], np.zeros((1, n)), np.linspace(-0.05, 0.04, n)[None]]
    got = newton.station_values(vehicle.tyre_setup(), vehicle.n_axles, args_of(vehicle), rows, compiled=False)
    ref = robust(vehicle, rows)
    assert_same(got, ref)
    assert got["fast"].all() and (np.abs(ref["longitudinal_work"][:, kappa == 0]).max(axis=0) > 0).all()


def test_compiled_stations_equal_the_virtual_machines(monkeypatch):
    """Compiled: the stations from the linear start, and from another design's steady state."""
    if not newton.can_compile():
        pytest.skip("no C compiler")
    vehicle = replace(light_commercial_vehicle(), kinematics="exact")
    rows = rows_of(KAPPA, SPEED)
    setup = vehicle.tyre_setup()
    got = newton.station_values(setup, vehicle.n_axles, args_of(vehicle), rows, compiled=True)
    assert got["fast"].all()
    ref = robust(vehicle, rows)
    assert_same(got, ref)
    monkeypatch.setattr(newton, "AUTO_COMPILE", True)
    monkeypatch.setattr(newton, "COMPILE_MIN", 0)
    start = np.vstack([got["beta"], got["steer"]]) * 0.97
    warm = newton.warm_station_values(setup, vehicle.n_axles, args_of(vehicle), rows, start)
    assert newton.compiled_warm_function.cache_info().currsize and warm["fast"].all()  # compiled, and held
    for key in ("beta", "steer"):
        np.testing.assert_allclose(warm[key], ref[key], rtol=1e-9, atol=1e-13)


@pytest.mark.parametrize("derivatives", list(newton.HESSIAN))
def test_route_totals_and_their_derivatives_are_the_homotopys(derivatives):
    """The duty cycle's totals over stations solved at speed: value and gradient in a steer gain (and the
    Hessian, where IPOPT takes it exact) equal those of the unrolled homotopy's graph, and central finite
    differences of its values."""
    import casadi as ca

    from models.route import PARAM_INPUTS, route_function

    vehicle = replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact")
    n, setup = KAPPA.size, vehicle.tyre_setup()
    rows = [ca.DM(r) for r in rows_of(KAPPA, SPEED)] + [ca.DM(np.full((1, n), 2.0))]
    d = ca.MX.sym("d")
    args = args_of(vehicle)
    steer = args[PARAM_INPUTS.index("steer")]
    args[PARAM_INPUTS.index("steer")] = ca.vertcat(steer[0], d, steer[2], steer[3])  # front2's gain the variable

    def graph(f):
        out = f(*args, *rows)
        total = ca.sum1(out[2]) + ca.sum1(out[1])  # the wear index and the longitudinal work over the route
        return ca.Function("g", [d], [total, ca.gradient(total, d), ca.hessian(total, d)[0], out[3]])

    solved = newton.route_function(setup, vehicle.n_axles, n, derivatives)  # held: it keeps its station solve alive
    fast = graph(solved)
    ref = graph(route_function(vehicle.n_axles, n, setup))
    d0, h = 0.7, 1e-4
    got, want = [float(v) for v in fast(d0)], [float(v) for v in ref(d0)]
    exact = 3 if newton.HESSIAN[derivatives] == "exact" else 2
    np.testing.assert_allclose(got[:exact], want[:exact], rtol=1e-9)
    assert got[3] < 1e-12
    values = [float(ref(d0 + k * h)[0]) for k in (-1, 0, 1)]
    assert got[1] == pytest.approx((values[2] - values[0]) / (2 * h), rel=1e-6)
    if exact == 3:
        assert got[2] == pytest.approx((values[2] - 2 * values[1] + values[0]) / h**2, rel=1e-4)


def test_stations_started_from_another_designs_steady_state_are_the_homotopys():
    """From the steady states at another steer gain of front2 (0.67 for 0.69) three Newton steps hold at every
    station but the 8 m corner at standstill (its 20 deg of steer move most); from a start far off (0.4 rad)
    they fail the check at every bend. The stations that fail are solved from the linear start: either way
    the values are the homotopy's at the design."""
    from models.route import PARAM_INPUTS

    vehicle = replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact")
    setup, rows, args = vehicle.tyre_setup(), rows_of(KAPPA, SPEED), args_of(vehicle)
    other = list(args)
    steer = np.array(args[PARAM_INPUTS.index("steer")]).ravel()
    other[PARAM_INPUTS.index("steer")] = np.array([steer[0], 0.67, steer[2], steer[3]])
    near = newton.station_values(setup, vehicle.n_axles, other, rows, compiled=False)
    ref = robust(vehicle, rows)
    far = np.full((2, KAPPA.size), 0.4)
    for start in (np.vstack([near["beta"], near["steer"]]), far):
        got = newton.warm_station_values(setup, vehicle.n_axles, args, rows, start)
        assert got["fast"].all()
        for key in ("beta", "steer"):
            np.testing.assert_allclose(got[key], ref[key], rtol=1e-9, atol=1e-13)
        assert got["residual"].max() < 1e-12
    warm = route_newton_warm(setup, args, rows)
    assert warm(np.vstack([near["beta"], near["steer"]]))[1:].all() and not warm(far)[KAPPA != 0].any()


def route_newton_warm(setup, args, rows):
    """start -> per station whether three Newton steps from it pass the check."""
    from models import _route_newton as route_newton

    f = route_newton.warm_function(setup).map(rows[0].shape[1])

    def held(start):
        out = dict(zip(f.name_out(), f(*args, *rows, start, 0)))
        return route_newton.converged(*(np.array(out[k]).ravel() for k in route_newton.CHECKS))
    return held


def test_a_route_with_a_station_beyond_the_force_peak_keeps_the_homotopys_values():
    """A station with no steady state (40 m/s^2 on Magic Formula tyres) is not polished: the route's totals
    and its residual are the homotopy graph's, so the duty cycle's residual check refuses the design."""
    import casadi as ca

    from models.route import route_function

    vehicle = replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact")
    kappa, speed = np.array([1 / 40.0, 1 / 40.0, 1 / 80.0]), np.array([10.0, 40.0, 12.0])
    rows = [ca.DM(r) for r in rows_of(kappa, speed)] + [ca.DM(np.ones((1, 3)))]
    setup, n_ax = vehicle.tyre_setup(), vehicle.n_axles
    got = newton.route_function(setup, n_ax, 3)(*args_of(vehicle), *rows)
    want = route_function(n_ax, 3, setup)(*args_of(vehicle), *rows)
    assert float(want[3]) > 1e-6
    for g, w in zip(got, want):
        np.testing.assert_allclose(np.array(g), np.array(w), rtol=1e-9)


def test_duty_cycle_optimum_is_the_same_on_the_limited_memory_hessian(tmp_path, monkeypatch):
    """Magic Formula tyres and the exact kinematics, two load cases: IPOPT on the one-step graph with its
    limited-memory Hessian reaches the optimum of the exact Hessian (two steps, and casadi's rootfinder) to
    1e-7 in the design and 1e-10 in the objective, and no design of a 201-point scan is better."""
    import yaml

    from optim.pipeline import load_study
    from optim.routes import _duty as duty
    from optim.routes import _loadcases as loadcases
    from optim.routes import build
    from optim.routes._spec import RouteBlockSpec

    data = {"study": "duty_hessian", "vehicle": {"preset": "heavy_passenger_vehicle"},
            "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [60.0]},
            "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
            "objective": {"measure": "max_axle"},
            "route": {"routes": [{"name": "a", "segments": [
                {"length": 40.0, "radius": 15.0, "speed_kmh": 15.0}, {"length": 30.0, "straight": True, "speed_kmh": 30.0},
                {"length": 100.0, "radius": -60.0, "speed_kmh": 40.0}]}],
                "load_cases": [{"name": "laden", "share": 0.6, "payload": {"mass": 1.0, "x": 0.0}},
                               {"name": "part", "share": 0.4, "payload": {"mass": 3000.0, "x": -2.0, "yaw_inertia": 5000.0}}]}}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    study = load_study(path)
    study = replace(study, vehicle=replace(on_truck_tyres(study.vehicle), kinematics="exact"))
    block = RouteBlockSpec.model_validate(study.spec["route"])
    routes = [build(r, block.profile, tmp_path) for r in block.routes]
    cases, _ = loadcases.resolve(block, study.vehicle)
    runs = {}
    for derivatives in ("gradient", "hessian", "rootfinder"):
        monkeypatch.setattr(newton, "DERIVATIVES", derivatives)
        prob = duty.build(study, routes, cases, block, "max_axle", (0, 1, 2, 3))
        assert prob.hessian == newton.HESSIAN[derivatives]
        runs[derivatives] = duty.solve(prob)
        assert runs[derivatives]["success"], runs[derivatives]
    best = runs["gradient"]
    for other in ("hessian", "rootfinder"):
        assert best["x"][0] == pytest.approx(runs[other]["x"][0], abs=1e-7)
        assert best["objective"] == pytest.approx(runs[other]["objective"], rel=1e-10)
    grid = np.linspace(0.3, 1.0, 201)
    scan = np.array(prob.functions()[0].map(grid.size)(grid[None, :])).ravel()
    assert best["objective"] <= scan.min() * (1 + 1e-12)
    assert 0.3 < best["x"][0] < 1.0  # an interior optimum: the gradient decides it


def test_first_schedule_falls_back_to_the_full_newton_steps_and_then_the_homotopy() -> None:
    """On Magic Formula tyres the first schedule (three Newton steps and a chord step) fails the check at the
    8 m corner at standstill; that station takes STEPS and holds: every station is the homotopy's, none from
    the homotopy itself."""
    from models import _route_newton as route_newton

    vehicle = replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact")
    setup, rows, args = vehicle.tyre_setup(), rows_of(KAPPA, SPEED), args_of(vehicle)
    f = route_newton.station_function(setup, route_newton.first_steps(setup)).map(KAPPA.size)
    out = {k: np.array(v) for k, v in zip(f.name_out(), f(*args, *rows))}
    first = route_newton.converged(*(out[k].ravel() for k in route_newton.CHECKS))
    assert not first.all() and first.sum() >= KAPPA.size - 2
    calls = []
    fixed = newton._fixed_steps

    def counted(setup: object, args: list, rows: list, steps: object, *rest: object) -> dict:
        calls.append((steps, rows[0].shape[1]))
        return fixed(setup, args, rows, steps, *rest)

    got = newton.station_values(setup, vehicle.n_axles, args, rows, compiled=False)
    assert_same(got, robust(vehicle, rows))
    assert got["fast"].all()
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(newton, "_fixed_steps", counted)
        newton.station_values(setup, vehicle.n_axles, args, rows, compiled=False)
    assert calls == [(route_newton.first_steps(setup), KAPPA.size), (route_newton.STEPS, int((~first).sum()))]


@pytest.mark.parametrize("fault", ["nan", "residual"])
def test_a_station_with_a_nan_or_unconverged_result_is_solved_again(fault: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """A station whose fixed steps give a NaN in any output (its residual below the tolerance: the residual's
    largest entry hides a NaN) or a residual above the tolerance is never used: it is solved again, and its
    values are the homotopy's."""
    vehicle = replace(light_commercial_vehicle(), kinematics="exact")
    setup, rows, args = vehicle.tyre_setup(), rows_of(KAPPA, SPEED), args_of(vehicle)
    fixed = newton._fixed_steps
    again = []

    def faulty(setup: object, args: list, rows: list, steps: object, *rest: object) -> dict:
        out = fixed(setup, args, rows, steps, *rest)
        if not again:  # the first schedule, at every station: station 3 spoilt
            if fault == "nan":
                out["lateral_forces"][0, 3] = np.nan
            else:
                out["residual"][0, 3] = 10 * newton.route_newton.RESIDUAL_TOL
        again.append(rows[0].shape[1])
        return out

    monkeypatch.setattr(newton, "_fixed_steps", faulty)
    got = newton.station_values(setup, vehicle.n_axles, args, rows, compiled=False)
    assert again == [KAPPA.size, 1]  # station 3 alone solved again
    assert_same(got, robust(vehicle, rows))
    assert np.isfinite(got["lateral_forces"]).all()


def test_the_branch_check_takes_det_j_at_the_solution() -> None:
    """``branch`` is det J at the returned steady state over det J at the linear start, with J the residual's
    Jacobian by casadi's AD of ``models._route_newton.residual_function`` (not of the solve's own graph)."""
    from models import _route_newton as route_newton

    for vehicle in (replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact"),
                    replace(light_commercial_vehicle(), kinematics="exact", model="two_track",
                            axles=tuple(replace(a, track_width=1.6) for a in light_commercial_vehicle().axles))):
        setup, rows, args = vehicle.tyre_setup(), rows_of(KAPPA, SPEED), args_of(vehicle)
        n = KAPPA.size
        solved = route_newton.station_function(setup, route_newton.first_steps(setup)).map(n)
        start = route_newton.station_function(setup, 0).map(n)  # no step: the linear start's (beta, delta)
        jac = route_newton.jacobian_function(setup).map(n)
        dets = []
        for f in (solved, start):
            out = dict(zip(f.name_out(), f(*args, *rows)))
            J = np.array(jac(np.vstack([np.array(out["beta"]), np.array(out["steer"])]), *args, *rows))
            J = J.reshape(2, n, 2).transpose(1, 0, 2)  # casadi's horizontal stacking of n 2 x 2 blocks
            dets.append(np.linalg.det(J))
        branch = np.array(dict(zip(solved.name_out(), solved(*args, *rows)))["branch"]).ravel()
        np.testing.assert_allclose(branch, dets[0] / dets[1], rtol=1e-9)
        assert (branch > route_newton.BRANCH_MIN).all()


def compiled_paths() -> list[bool]:
    from optim.sweep import _vector as vector

    return [False] + ([True] if vector.vector_path() else [])


@pytest.mark.parametrize("vector", compiled_paths())
def test_compiled_stations_vector_and_scalar_equal_the_virtual_machine(vector: bool) -> None:
    """The first schedule compiled with the stations' loop innermost, on the vector path (a register of stations
    per instruction, libmvec) and the scalar path, over a number of stations that is no multiple of four or eight:
    every output equals casadi's virtual machine on the same graph (to 1e-12, the vector path's libmvec and
    FMA), the same stations pass the check, and two threads give the bits of one."""
    import tempfile
    from pathlib import Path

    from models import _route_newton as route_newton
    from models.route import PARAM_INPUTS
    from optim.sweep._vector import BatchFunction, vector_path

    if not newton.can_compile():
        pytest.skip("no C compiler")
    vehicle = replace(light_commercial_vehicle(), kinematics="exact")
    setup = vehicle.tyre_setup()
    kappa, speed = np.tile(KAPPA, 37)[:293], np.tile(SPEED, 37)[:293] * np.linspace(0.5, 1.2, 293)
    rows = rows_of(kappa, speed)
    f = route_newton.station_function(setup, route_newton.first_steps(setup))
    if vector == vector_path():  # the machine's own path: the engine's library of this graph, compiled once per process
        b = newton.compiled_station_function(setup, route_newton.first_steps(setup), None)  # as station_values calls it
    else:
        with tempfile.TemporaryDirectory() as folder:
            b = BatchFunction(f, cache_dir=Path(folder), vector=vector)
    assert b.vector == vector
    sizes = [f.nnz_out(j) for j in range(f.n_out())]
    got = newton.batch_values(b, f.name_out(), sizes, args_of(vehicle), rows, threads=1)
    two = newton.batch_values(b, f.name_out(), sizes, args_of(vehicle), rows, threads=2)
    ref = newton.evaluate(f.map("vm", "serial", kappa.size, list(range(len(PARAM_INPUTS))), []),
                          [np.array(a, float) for a in args_of(vehicle)] + rows)
    for key in f.name_out():
        assert np.array_equal(got[key], two[key]), key
        if key not in route_newton.CHECKS:
            np.testing.assert_allclose(got[key], ref[key], rtol=1e-12, atol=1e-14 * np.abs(ref[key]).max(), err_msg=key)
    held = [route_newton.converged(*(o[k].ravel() for k in route_newton.CHECKS)) for o in (got, ref)]
    assert np.array_equal(*held) and held[0].sum() > 250


def test_compiled_station_values_with_straights_equal_the_homotopy() -> None:
    """``station_values`` compiled (vector path where the machine has it, both threads), bends and flat
    straights (accelerating, braking, on a grade): every output is the homotopy's."""
    if not newton.can_compile():
        pytest.skip("no C compiler")
    vehicle = replace(light_commercial_vehicle(), kinematics="exact")
    kappa = np.array([0.0, 1 / 40.0, 0.0, 0.0, -1 / 90.0, 0.0, 1 / 12.0])
    speed = np.array([3.0, 8.0, 15.0, 20.0, 12.0, 0.0, 2.0])
    n = kappa.size
    rows = [kappa[None], speed[None], np.linspace(-1.2, 0.8, n)[None], np.zeros((1, n)), np.linspace(-0.05, 0.04, n)[None]]
    got = newton.station_values(vehicle.tyre_setup(), vehicle.n_axles, args_of(vehicle), rows, compiled=True)
    assert_same(got, robust(vehicle, rows))
    assert got["fast"].all()


def test_an_owner_builds_each_station_function_once_and_keeps_its_solve_alive():
    """The route's Newton-solved function belongs to the store it was built in (``optim.runtime._caches.Caches.stations``):
    asked again of one store it is the same function, of another a function of its own; a graph built on it
    evaluates after every other reference to the function is gone (casadi holds its station solve weakly),
    with the homotopy graph's values, and so does a problem's graph after the store emptied at its limit
    (the problem holds what it calls: ``StationFunctions``)."""
    import gc

    import casadi as ca

    from models.route import route_function
    from optim.runtime._caches import Store

    vehicle = replace(on_truck_tyres(heavy_passenger_vehicle()), kinematics="exact")
    setup, n_ax, n = vehicle.tyre_setup(), vehicle.n_axles, KAPPA.size
    rows = [ca.DM(r) for r in rows_of(KAPPA, SPEED)] + [ca.DM(np.full((1, n), 2.0))]
    owner, other = Store(8), Store(8)
    f = newton.route_function(setup, n_ax, n, stations=owner)
    assert newton.route_function(setup, n_ax, n, stations=owner) is f and len(owner) == 1
    assert newton.route_function(setup, n_ax, n, stations=other) is not f
    d = ca.MX.sym("d")
    args = args_of(vehicle)
    args[0] = args[0] * d  # the axle positions scaled by the design
    g = ca.Function("g", [d], f(*args, *rows))
    del f
    gc.collect()
    want = route_function(n_ax, n, setup)(*[a * 1.02 if i == 0 else a for i, a in enumerate(args_of(vehicle))], *rows)
    held = newton.StationFunctions(Store(1))
    h = newton.route_function(setup, n_ax, n, stations=held)
    newton.route_function(setup, n_ax, 3, stations=held)  # the store at its limit: emptied, h held by the problem
    assert len(held.store) == 1 and len(held.held) == 2
    g_held = ca.Function("g_held", [d], h(*args, *rows))
    del h
    gc.collect()
    for got in (g(1.02), g_held(1.02)):
        for mine, ref in zip(got[:3], want[:3]):  # the totals; the residuals are each solve's own, both at round-off
            np.testing.assert_allclose(np.array(mine), np.array(ref), rtol=1e-9)
        assert float(got[3]) < 1e-12
