study: fig3
description: >
  Seed Fig. 3: the light commercial vehicle (2 axles, preset) with (a) half and (b) twice the
  cornering stiffness of both axles, steady state after a 1 deg step steer at 20-100 km/h.
vehicle:
  preset: light_commercial_vehicle
maneuver:
  kind: step_steer
  steer_deg: 1.0
  speeds_kmh: [20, 30, 40, 50, 60, 70, 80, 90, 100]
variants:
  finding: Fig. 3
  claim: With half or with twice the cornering stiffness the rear axle still suffers the most severe wear.
  note: >
    The paper adds that the wear follows the stiffness ("the lateral force is proportional to the
    cornering stiffness; consequently, the proportionality appears"). On a given circle the axle
    forces of a two-axle vehicle are fixed by statics, so the wear C alpha^2 = F^2/C goes as 1/C:
    half the stiffness doubles every axle's wear, twice the stiffness halves it (the fixed_path
    table: +100 % and -50 %). Under the fixed input the softer vehicle also turns more (it
    oversteers more), which adds to its wear. Scaling both axles alike keeps the slip-angle balance
    and the load shares, so the ranking of the axles - the paper's claim - cannot change; it rests
    on the same preset numbers as Fig. 2b (swept below).
  base_expect: {worst_axle: rear}
  items:
    - name: C x 0.5
      modify: [{name: cornering_stiffness_scale, value: 0.5}]
      expect: {worst_axle: rear}
    - name: C x 2
      modify: [{name: cornering_stiffness_scale, value: 2.0}]
      expect: {worst_axle: rear}
  sensitivity:
    modify: {name: cg_shift, value: 0.0}
    values: [-0.05, 0.0, 0.05, 0.1]
    label: CG moved forward [m]
