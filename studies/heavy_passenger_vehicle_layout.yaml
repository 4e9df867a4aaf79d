study: heavy_passenger_vehicle_layout
description: >
  Layout of the heavy passenger vehicle with realistic unequal loads (preset
  heavy_passenger_vehicle_unequal: 5.8 / 5.8 / 7.2 / 7.2 t, CG height 1.3 m,
  linear tyres from the 315/80R22.5 file): the steering relation of axle front2
  together with the spacing of the two front axles (Ld) and the spread of the
  rear tandem (Lt), minimising the worst axle's wear (max_axle) on a 200 m
  circle at 20-100 km/h (fixed_path), understeer gradient within 25 % of the
  original. Axle loads follow the moved axles (load-sharing rule). With three
  variables there is no dense grid: optuna (TPE), IPOPT from 16 Sobol starts
  and IPOPT polishing the 5 best trials give the evidence.
vehicle:
  preset: heavy_passenger_vehicle_unequal
maneuver:
  kind: fixed_path
  radius: 200.0          # m: at most 3.9 m/s^2 (100 km/h on 100 m would ask 7.7, past the tyres' friction limit)
  speeds_kmh: [20, 40, 60, 80, 100]
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
    - {name: Ld, bounds: [1.5, 2.5]}     # m, baseline 1.93
    - {name: Lt, bounds: [1.3, 2.0]}     # m, baseline 1.40; twin 315/80R22.5 tyres (1.07 m) need >= 1.3
  constraints:
    - {metric: understeer_gradient, max_rel_change: 0.25}
objective:
  measure: max_axle
wear: {}               # tread life per axle (12 mm usable tread, 1150 kg/m^3, the cited abrasion coefficient) and the tread-life optimum
search:
  trials: 400
  sampler: tpe
  multistart: 16
  polish: 5
