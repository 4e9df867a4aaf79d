study: heavy_passenger_vehicle
description: >
  Four-axle heavy passenger vehicle (two steered front axles, rear tandem) with realistic unequal
  loads (preset heavy_passenger_vehicle_unequal: 5.8 / 5.8 / 7.2 / 7.2 t, CG height 1.3 m, tyres
  315/80R22.5 linearised at each static load): the steering relation of the second axle (its steer
  gain against the first) that wears the tyres least on a 200 m circle driven at 20-100 km/h, with
  the understeer gradient kept within 25 % of the original. The upper bound 1.0 steers both front
  axles alike (parallel steering). The report gives the evidence that it is the best in the bounds
  (optuna, IPOPT multistart, a dense grid), the convex bound of any steering, wear against handling,
  and the Magic Formula twin of the answer (Tyres section). The objective is the paper's Eq. 11 index
  (load-weighted); the report leads with the tread life per axle, and the comparison gives the answer
  under physical friction work and tread life (max_tyre_friction_work, tread_life), which keep the
  first tyres longest at a steer gain near 0.72, not 1.0.
vehicle:
  preset: heavy_passenger_vehicle_unequal
maneuver:
  kind: fixed_path
  radius: 200.0          # m: at most 3.9 m/s^2 lateral acceleration
  steer_deg: 1.0         # for the step_steer comparison below
  speeds_kmh: [20, 40, 60, 80, 100]
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
  constraints:
    - {metric: understeer_gradient, max_rel_change: 0.25}
objective:
  measure: max_axle
compare:                # the answer under the paper's Eq. 11 index (total, max_axle) and under physical friction work
  kinds: [step_steer, fixed_path]
  measures: [total, max_axle, friction_work, max_tyre_friction_work, tread_life]
wear: {}               # tread life per axle: 12 mm usable tread, 1150 kg/m^3, the cited abrasion coefficient
bound: {}              # convex lower bound: front1 and front2 steered independently at each speed
pareto:                # wear against the change of the understeer gradient
  handling: understeer_gradient_change
  trials: 300
  sampler: nsga2
search:                # is it the best in the bounds? optuna TPE, IPOPT multistart and polish, dense grid
  trials: 200
  sampler: tpe
  multistart: 8
  polish: 3
