study: fig2b
description: >
  Seed Fig. 2b: steady-state wear of each axle of the light commercial vehicle (2 axles, preset)
  after a 1 deg step steer, at 20-100 km/h.
vehicle:
  preset: light_commercial_vehicle
maneuver:
  kind: step_steer
  steer_deg: 1.0
  speeds_kmh: [20, 30, 40, 50, 60, 70, 80, 90, 100]
variants:
  finding: Fig. 2b
  claim: The tyre wear of the rear axle is more severe than that of the front axle, at every speed.
  base_expect: {worst_axle: rear}
  note: >
    For one vehicle the two comparisons give the same ranking at each speed (the fair circle is
    the one the step steer drives). Which axle wears more depends on numbers the paper does not
    give: the load share (wear is proportional to F_N) and the slip-angle balance (the understeer
    gradient K = (m/L)(b/C_f - a/C_r)). The preset's CG lies 1.204 m behind the front axle, so
    the rear carries 52 % of the weight, and with nearly equal axle stiffnesses the van
    oversteers slightly and the rear also slips more. The sensitivity moves the CG forward
    (cornering stiffnesses held, loads from statics): a CG a few centimetres further forward
    makes the front axle the worse one.
  sensitivity:
    modify: {name: cg_shift, value: 0.0}
    values: [-0.15, -0.1, -0.05, 0.0, 0.05, 0.1, 0.15]
    label: CG moved forward [m]
