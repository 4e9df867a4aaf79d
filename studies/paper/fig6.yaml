study: fig6
description: >
  Seed Fig. 6: the heavy passenger vehicle (4 axles, two steered, preset) with the steering
  relation of the second axle (its steer gain against the first) 5 % and 14 % smaller than the
  original, and at the optimum the engine finds by IPOPT (total wear over the speeds), steady
  state after a 1 deg step steer at 20-100 km/h.
vehicle:
  preset: heavy_passenger_vehicle
maneuver:
  kind: step_steer
  steer_deg: 1.0
  speeds_kmh: [20, 30, 40, 50, 60, 70, 80, 90, 100]
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
objective:
  measure: total
variants:
  finding: Fig. 6
  claim: >
    A steering relation 5 % or 14 % smaller than the original reduces the wear of the second, third
    and fourth axles, and an optimal relation exists (the 14 % smaller one).
  items:
    - name: relation x 0.95
      modify: [{name: steer, axle: front2, scale: 0.95}]
      expect: {change: lower, axles: [front2, rear1, rear2], tolerance_percent: 0.5}
    - name: relation x 0.86
      modify: [{name: steer, axle: front2, scale: 0.86}]
      expect: {change: lower, axles: [front2, rear1, rear2], tolerance_percent: 0.5}
    - name: engine optimum
      optimise: true
      expect: {optimum: below, change: lower, axles: [front2, rear1, rear2], tolerance_percent: 0.5}
  sensitivity:
    modify: {name: steer, axle: front2, value: 0.6937}
    values: [0.65, 0.6937, 0.75, 0.8, 0.85]
    label: original steer gain of front2 [-]
    focus: engine optimum
