study: light_commercial_vehicle
description: >
  Two-axle light commercial vehicle (UAZ-452 van): steady-state wear of each
  axle under the seed's 1 deg step steer at 20-100 km/h, and the wheelbase
  scale in +/-10 % that wears least on a 100 m circle.
vehicle:
  preset: light_commercial_vehicle
maneuver:
  kind: fixed_path
  radius: 100.0
  steer_deg: 1.0
  speeds_kmh: [20, 40, 60, 80, 100]
design:
  variables:
    - {name: wheelbase_scale, bounds: [0.9, 1.1]}
objective:
  measure: total
compare:
  kinds: [step_steer, fixed_path]
  measures: [total, max_axle]
