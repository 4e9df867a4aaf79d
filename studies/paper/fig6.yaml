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
  note: >
    A fixed steering input rewards any relation that turns the vehicle less: the engine's
    step_steer optimum sits at the search's lower bound (0.3) for every original relation of the
    sweep, so the paper's interior optimum 14 % below the original is not what the fixed-input
    comparison gives with this preset. On the same circle the total-wear optimum the engine finds
    is the kinematic relation (turn centre on the tandem's centre line, s_2 = 0.6937 here), for
    every original of the sweep: a relation 14 % below the original is optimal when the original
    is steered about 16 % beyond kinematic (0.6937/0.86 = 0.81). Lowering the second axle's gain
    lowers its own wear but raises the first axle's and, slightly, the tandem's: on the same circle
    the axles must still produce the same total force and moment, so the wear moves between the
    axles. The paper's "axles 2-4 wear less" is the fixed-input effect of the vehicle turning less.
  sensitivity:
    modify: {name: steer, axle: front2, value: 0.6937}
    values: [0.65, 0.6937, 0.75, 0.8, 0.85]
    label: original steer gain of front2 [-]
    focus: engine optimum
