study: fig5b
description: >
  Seed Fig. 5b: steady-state wear of each axle of the heavy passenger vehicle (4 axles, two
  steered, preset) after a 1 deg step steer, at 20-100 km/h.
vehicle:
  preset: heavy_passenger_vehicle
maneuver:
  kind: step_steer
  steer_deg: 1.0
  speeds_kmh: [20, 30, 40, 50, 60, 70, 80, 90, 100]
variants:
  finding: Fig. 5b
  claim: In the vehicle with two steering axles the second axle's tyre wear is more severe than the others'.
  base_expect: {worst_axle: front2}
  note: >
    The paper does not give its steering relation. The preset steers the second axle by the
    kinematic relation (s_2 = 0.694, turn centre on the tandem's centre line), which gives the
    second axle the least slip of the front pair; the rear tandem's outer axle (rear2, farthest
    from the turn centre line) then wears most. The sensitivity sweeps the original relation:
    the second axle becomes the worst at every speed only when it is steered well beyond the
    kinematic relation (0.9 and above in the sweep) - consistent with the paper's Fig. 6, where a
    smaller relation helps, if its vehicle's original relation was of that kind.
  sensitivity:
    modify: {name: steer, axle: front2, value: 0.6937}
    values: [0.6, 0.6937, 0.8, 0.9, 1.0, 1.1]
    label: original steer gain of front2 [-]
