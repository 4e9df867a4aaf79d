study: heavy_passenger_vehicle_sweep_mf
description: >
  The four-axle heavy passenger vehicle of heavy_passenger_vehicle_sweep (preset
  heavy_passenger_vehicle_unequal: 5.8 / 5.8 / 7.2 / 7.2 t, CG height 1.3 m) on its
  315/80R22.5 Magic Formula tyres (PAC2002 file) with lateral load transfer, not linearised:
  a reduced Sobol sweep of the second axle's steer gain, the front axle spacing Ld, the tandem
  spread Lt and the front axle's cornering stiffness, each design driven on a 200 m circle at
  20-100 km/h (up to 3.9 m/s^2). The sweep keeps counts, the best designs, heat maps and
  histograms, no rows; every design-speed point is a Newton-solved steady state.
vehicle:
  preset: heavy_passenger_vehicle_unequal
  tyre_model: magic_formula
maneuver:
  kind: fixed_path
  radius: 200.0          # m
  speeds_kmh: [20, 40, 60, 80, 100]
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
    - {name: Ld, bounds: [1.5, 2.5]}                     # m
    - {name: Lt, bounds: [1.1, 2.0]}                     # m
    - {name: cornering_stiffness, axle: front1, bounds: [280000.0, 460000.0]}  # N/rad
  constraints:
    - {metric: understeer_gradient, max_rel_change: 0.25}
objective:
  measure: max_axle
sweep:
  method: sobol
  store: reduced
  points: 1000000        # designs, x 5 speeds = 5e6 design-speed points
  seed: 1
  chunk_size: 100000
  best: 10
