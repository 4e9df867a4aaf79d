"""The transient stage: its settled wear rate per metre equals the core's steady-state wear, and its
claim check reads the numbers (the settled ranking), not the transient."""
import json

import numpy as np
import yaml

from models.presets import heavy_passenger_vehicle
from optim import run
from tests.optim.placeholder_figures import placeholder_figures


def test_transient_stage_settles_on_the_core_baseline(tmp_path):
    # the coach preset's numbers on linear tyres without a tyre file: the transient and the core are what is
    # compared, and without the file no tyres stage runs (nor draws its figure) beside them
    v = heavy_passenger_vehicle()
    vehicle = {"mass": v.mass, "yaw_inertia": v.yaw_inertia, "axles": [
        {"name": a.name, "x": a.x, "cornering_stiffness": a.cornering_stiffness, "steer": a.steer, "load": a.load,
         "tyres": a.tyres} for a in v.axles]}
    f = tmp_path / "t.yaml"
    f.write_text(yaml.safe_dump({
        "study": "t", "vehicle": vehicle,
        "maneuver": {"kind": "step_steer", "steer_deg": 1.0, "speeds_kmh": [40, 75]},
        "transient": {"speeds_kmh": [40, 75], "duration": 30.0, "points": 61, "claim": "c",
                      "expect": {"worst_axle": "rear2"}},
    }))
    with placeholder_figures(drawn=("optim.analyses.transient._plots",)):  # the transient's figure drawn, the core's placeholders
        res = json.loads(run(f, tmp_path / "out").results_json.read_text())
    tr = res["transient"]
    for k, r in enumerate(tr["runs"]):
        np.testing.assert_allclose(np.array(r["settled_wear_power"]) / r["speed"], res["baseline"]["wear"][k], rtol=1e-9)
    # the preset's rear2 has the largest steady wear at both speeds (see the core's table)
    assert all(np.argmax(w) == 3 for w in res["baseline"]["wear"])
    assert tr["verdict"] == "holds"
    assert (tmp_path / "out" / "transient.png").stat().st_size > 10_000
