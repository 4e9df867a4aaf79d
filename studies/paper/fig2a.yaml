study: fig2a
description: >
  Seed Fig. 2a: the light commercial vehicle (2 axles, preset) after a 1 deg step steer at 20, 60
  and 100 km/h - side slip, yaw rate, per-axle wear rate (friction power) and cumulative wear,
  from straight running to the steady state.
vehicle:
  preset: light_commercial_vehicle
maneuver:
  kind: step_steer
  steer_deg: 1.0
  speeds_kmh: [20, 60, 100]
transient:
  finding: Fig. 2a
  claim: >
    After a 1 deg step steer the wear of each axle settles to a steady value, and the rear axle's
    wear is the more severe at every speed.
  speeds_kmh: [20, 60, 100]
  duration: 3.0
  points: 301
  expect: {worst_axle: rear}
  note: >
    The rear axle's settled wear is the larger because it carries 52 % of the weight and, the
    preset oversteering slightly (K < 0), also slips more (see Fig. 2b's report). The time
    history adds what the steady state cannot say: the front axle slips by the whole steering
    angle before the van has turned, so at low speed, where the settled slip is small, the front
    wears more over a short manoeuvre.
