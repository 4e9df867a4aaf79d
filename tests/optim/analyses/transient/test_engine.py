"""The transient engine: a step response's typed series is the model's, and the worst-axle checks
read the numbers."""
import dataclasses

import numpy as np

from models.presets import light_commercial_vehicle
from models.transient import StepResponse, step_response
from optim.analyses.transient._engine import response_at, worst_axle_checks
from optim.analyses.transient._sections import StepSeries, TransientRun


def test_the_typed_series_holds_the_models_step_response_field_for_field():
    assert [f.name for f in dataclasses.fields(StepSeries)] == [f.name for f in dataclasses.fields(StepResponse)]
    v, t = light_commercial_vehicle(), np.linspace(0.0, 2.0, 21)
    run = response_at(v, 60 / 3.6, np.radians(1.0), t, 1.0)
    r = step_response(v, 60 / 3.6, np.radians(1.0), t, 1.0)
    assert run.response.to_dict() == r.to_dict()
    assert run.cumulative_wear == r.cumulative_wear[-1].tolist()
    np.testing.assert_allclose(run.peak_wear_power, r.wear_power.max(axis=0))


def _run(kmh, settled, cumulative):
    return TransientRun(speed=kmh / 3.6, settling_time=1.0, response=None, settled_wear_power=settled,
                        peak_wear_power=settled, overshoot_percent=[0.0, 0.0], initial_wear_power=[0.0, 0.0],
                        cumulative_wear=cumulative, cumulative_wear_ratio_to_settled=[1.0, 1.0])


def test_the_worst_axle_checks_name_each_speed_where_another_axle_wears_more():
    runs = [_run(20, [1.0, 2.0], [3.0, 1.0]), _run(60, [1.0, 5.0], [1.0, 4.0])]
    settled, cumulative = worst_axle_checks(runs, ["front", "rear"], "rear")
    assert settled.holds and settled.value == "yes" and settled.check == "rear has the largest settled wear rate at every speed"
    assert not cumulative.holds and cumulative.value == "no (20 km/h: front)"
    assert cumulative.check.startswith("rear has the largest cumulative wear at every speed (beyond the paper's claim")
