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
  claim: >
    With half or with twice the cornering stiffness the rear axle still wears most (and the wear
    follows the stiffness in proportion).
  base_expect: {worst_axle: rear}
  items:
    - name: C x 0.5
      modify: [{name: cornering_stiffness_scale, value: 0.5}]
      expect: {worst_axle: rear}
    - name: C x 2
      modify: [{name: cornering_stiffness_scale, value: 2.0}]
      expect: {worst_axle: rear}
