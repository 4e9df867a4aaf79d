"""The step response's interactive figure on a small results block: traces, units on every axis, and the figure is
what plotly.graph_objects validates it to."""
import numpy as np
import plotly.graph_objects as go

from optim.analyses.transient._web import transient
from tests.optim.web.test_figures import plain


def _titles(fig):
    lay = fig["layout"]
    return [lay[k]["title"]["text"] for k in sorted(lay) if k.startswith(("xaxis", "yaxis"))]


def test_transient_traces_and_axes():
    t = np.linspace(0, 2, 21)
    runs = []
    for v in (10.0, 20.0):
        power = np.column_stack([np.exp(-t) + 1, 1 - np.exp(-t)])  # front starts high, rear from 0
        zeros = np.zeros_like(power).tolist()  # series the figure does not draw
        runs.append({"speed": v, "response": {"time": t.tolist(), "speed": v, "steer": 0.01745,
                                              "beta": (-0.01 * t).tolist(), "yaw_rate": (0.1 * (1 - np.exp(-t))).tolist(),
                                              "lateral_acceleration": (0.1 * v * (1 - np.exp(-t))).tolist(),
                                              "slip_angles": zeros, "lateral_forces": zeros, "wear_power": power.tolist(),
                                              "wear_per_metre": (power / v).tolist(),
                                              "cumulative_wear": np.cumsum(power, axis=0).tolist()},
                     "settled_wear_power": [1.0, 1.0], "peak_wear_power": [2.0, 1.0], "settling_time": 1.0,
                     "overshoot_percent": [100.0, 0.0], "initial_wear_power": [2.0, 0.0], "cumulative_wear": [3.0, 1.0],
                     "cumulative_wear_ratio_to_settled": [1.5, 0.5]})
    res = {"study": "s", "transient": {"claim": "", "finding": "", "note": "", "axles": ["front", "rear"], "steer": 0.01745,
                                       "duration": 2.0, "runs": runs, "checks": [], "holds": {}, "verdict": ""}}
    (fig,) = transient(res)
    assert plain(fig) == plain(go.Figure(fig).to_dict())
    assert len(fig["data"]) == 2 * (2 + 2 * 2)  # per speed: yaw rate, side slip; per axle: wear rate, cumulative wear
    titles = _titles(fig)
    assert len(titles) == 8 and all(t and t.endswith("]") for t in titles)  # every axis has its unit
    assert fig["data"][0]["y"][-1] == np.degrees(runs[0]["response"]["yaw_rate"][-1])  # rad/s shown in deg/s
    assert fig["layout"]["yaxis4"]["type"] == "log" and fig["layout"]["yaxis3"]["type"] == "linear"  # peak/settled 2 < 5: linear
