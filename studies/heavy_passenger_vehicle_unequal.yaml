study: heavy_passenger_vehicle_unequal
description: >
  Steering relation of axle front2 of the paper's 4-axle heavy passenger vehicle with realistic
  unequal loads (5.8/5.8/7.2/7.2 t): the total-wear optimum on a 200 m circle at 20-100 km/h (at
  most 3.9 m/s^2, below the friction and wheel-lift limits), under the linear tyre (each axle's
  315/80R22.5 file linearised at its static load) and, in the Tyres section, re-optimised on the
  Magic Formula with lateral load transfer. The equal-load theorem (docs/theorem.md) does not apply:
  the loads are unequal.
vehicle:
  preset: heavy_passenger_vehicle_unequal
maneuver:
  kind: fixed_path
  radius: 200.0          # m
  speeds_kmh: [20, 40, 60, 80, 100]
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
  constraints:
    - {metric: srt, min: 0.40}   # g: the performance-based standards' static rollover threshold for a bus
objective:
  measure: total
wear: {}               # tread life per axle (12 mm usable tread, 1150 kg/m^3, the cited abrasion coefficient) and the tread-life optimum
