study: light_commercial_vehicle
description: >
  Two-axle light commercial vehicle (UAZ-452 van): steady-state wear of each
  axle under the seed's 1 deg step steer at 20-100 km/h, the wheelbase scale
  in +/-10 % that wears least under that fixed steering input, and whether the
  answer survives the fair comparison on a 200 m circle.
vehicle:
  preset: light_commercial_vehicle
maneuver:
  kind: step_steer       # the seed's comparison; compare shows the fixed_path answer
  radius: 200.0          # m: at most 3.9 m/s^2 lateral acceleration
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
