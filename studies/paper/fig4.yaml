study: fig4
description: >
  Seed Fig. 4: the light commercial vehicle (2 axles, preset) 10 % longer and 10 % shorter (every
  axle's distance from the CG scaled, so the load shares stay), steady state after a 1 deg step
  steer at 20-100 km/h.
vehicle:
  preset: light_commercial_vehicle
maneuver:
  kind: step_steer
  steer_deg: 1.0
  speeds_kmh: [20, 30, 40, 50, 60, 70, 80, 90, 100]
variants:
  finding: Fig. 4
  claim: >
    Neither a 10 % longer nor a 10 % shorter vehicle changes the rear axle's condition (it still
    wears most), and the 10 % longer one wears about 15 % less than the original.
  items:
    - name: 10 % longer
      modify: [{name: wheelbase_scale, value: 1.1}]
      expect: {worst_axle: rear, change: lower, about_percent: -15, tolerance_percent: 5}
    - name: 10 % shorter
      modify: [{name: wheelbase_scale, value: 0.9}]
      expect: {worst_axle: rear}
  note: >
    On a given circle the lateral forces of a two-axle vehicle follow from statics alone,
    F_f = m a_y b/L and F_r = m a_y a/L; scaling a and b together leaves them, the slip angles
    alpha = F/C and so the wear unchanged, exactly. The longer vehicle's gain under a fixed
    steering input is the yaw gain's: the same steering angle turns a longer vehicle on a wider
    circle (omega/delta = V/(L + K V^2)), less lateral acceleration, less wear - the designer
    would steer more and get the original's wear back.
  sensitivity:
    modify: {name: cg_shift, value: 0.0}
    values: [-0.1, -0.05, 0.0, 0.05, 0.1]
    label: CG moved forward [m]
    focus: 10 % longer
