study: truck_8x4_roll_design
description: >
  The roll stiffness distribution of the laden 8x4 rigid truck (32 t, static roll model, Magic
  Formula tyres) as a design variable: the share of the total roll stiffness (2.2 MN m/rad, held)
  on the two steered axles, the tandem taking the rest, that minimises the total wear on a 100 m
  circle at 30-65 km/h (up to 3.3 m/s^2, below the tandem's inner-wheel lift), with the static
  rollover threshold kept at 0.50 g or more (docs/roll.md).
vehicle:
  preset: truck_8x4_laden
  tyre_model: magic_formula
maneuver:
  kind: fixed_path
  radius: 100.0          # m
  speeds_kmh: [30, 40, 50, 60, 65]
design:
  variables:
    # the steered axles' share; each group keeps its axles' ratio (the preset: 0.6 / 2.2 MN m/rad)
    - {name: roll_stiffness_front_share, bounds: [0.15, 0.85]}
  constraints:
    - {metric: srt, min: 0.50}   # g: the preset's 0.505 g kept (the standards' minimum is 0.35 g)
objective:
  measure: total
