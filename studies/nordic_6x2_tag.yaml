study: nordic_6x2_tag
description: >
  Steering relation of axle tag of the Nordic 6x2 truck unit with a steered tag axle (OpenPBS, 26
  t): the total-wear optimum on a 200 m circle at 20-100 km/h (at most 3.9 m/s^2, below the friction
  and wheel-lift limits), under the linear tyre (each axle's 315/80R22.5 file linearised at its
  static load) and, in the Tyres section, re-optimised on the Magic Formula with lateral load
  transfer. The equal-load theorem (docs/theorem.md) does not apply: the loads are unequal.
vehicle:
  preset: nordic_6x2_tag
maneuver:
  kind: fixed_path
  radius: 200.0          # m
  speeds_kmh: [20, 40, 60, 80, 100]
design:
  variables:
    - {name: steer, axle: tag, bounds: [-1.0, 0.5]}
  constraints:
    - {metric: srt, min: 0.35}   # g: the performance-based standards' static rollover threshold for a heavy vehicle
objective:
  measure: total
wear: {}               # tread life per axle (12 mm usable tread, 1150 kg/m^3, the cited abrasion coefficient) and the tread-life optimum
