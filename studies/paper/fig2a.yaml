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
    After a 1 deg step steer the wear of each axle rises to a steady value within the transient,
    and the rear axle's wear is the more severe at every speed.
  speeds_kmh: [20, 60, 100]
  duration: 1.5
  points: 301
  expect: {worst_axle: rear}
  note: >
    The van's yaw and side-slip modes are fast (settled within about half a second), so the
    cumulative wear of a manoeuvre of a few seconds is close to the settled rate times the time;
    the steady-state formula (Eq. 11) is a good measure of a step steer. The rear axle wears more
    because it carries 52 % of the weight and, the preset oversteering slightly (K < 0), also
    slips more.
