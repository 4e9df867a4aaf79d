study: fig5a
description: >
  Seed Fig. 5a: the heavy passenger vehicle (4 axles, two steered, preset) after a 1 deg step
  steer at 75 km/h - side slip, yaw rate, per-axle wear rate and cumulative wear.
vehicle:
  preset: heavy_passenger_vehicle
maneuver:
  kind: step_steer
  steer_deg: 1.0
  speeds_kmh: [75]
transient:
  finding: Fig. 5a
  claim: At 75 km/h after a 1 deg step steer the second axle's tyre wear is the most severe.
  speeds_kmh: [75]
  duration: 6.0
  points: 601
  expect: {worst_axle: front2}
  note: >
    The ranking of the axles is set by the steady state (see Fig. 5b's report); the transient
    only adds an overshoot of some axles' wear rate. The preset's second axle is steered by the
    kinematic relation (turn centre on the tandem's centre line), which keeps its slip below the
    first axle's.
