study: truck_8x4_roll
description: >
  Roll stiffness moved between the steered axles and the driven tandem of the laden 8x4 rigid truck
  (32 t, static roll model, Magic Formula tyres) on a 100 m circle at 30-65 km/h, up to 3.3 m/s^2,
  near the tandem's inner-wheel lift: the same total roll stiffness (2.2 MN m/rad) split front-heavy
  or tandem-heavy, and each axle's wear against the preset's split (docs/roll.md).
vehicle:
  preset: truck_8x4_laden
  tyre_model: magic_formula
maneuver:
  kind: fixed_path
  radius: 100.0          # m
  speeds_kmh: [30, 40, 50, 60, 65]
variants:
  finding: roll stiffness split
  claim: >
    Moving roll stiffness onto an axle group moves lateral load transfer, and so wear, onto it: a
    tandem-heavy split wears the tandem more and the steered axles less, a front-heavy split the
    other way. This needs load-sensitive tyres: a linear tyre's force does not depend on its load,
    so under the linear tyre the split changes nothing.
  note: >
    The roll moment is shared by roll stiffness, so the stiffer group takes more of the load transfer;
    the Magic Formula's load sensitivity (peak force and cornering stiffness grow less than the load)
    makes an axle with more transfer slip more for its share of the lateral force, and wear (friction
    work F alpha) follows the slip. The total roll stiffness, and so the roll angle, stays the same
    while no wheel has lifted. Closer to the limit the tandem-heavy split is the worse one: its
    tandem lifts its inner wheels first, and past that lift every further roll moment goes to the
    steered axles, whose roll stiffness then has to hold the body alone (docs/roll.md); the top
    speed stays below that lift, where the static roll model's small roll angles hold.
  kinds: [fixed_path]
  radius: 100.0
  items:
    - name: front-heavy
      modify:
        - {name: roll_stiffness, axle: front1, value: 6.0e5}
        - {name: roll_stiffness, axle: front2, value: 6.0e5}
        - {name: roll_stiffness, axle: rear1, value: 5.0e5}
        - {name: roll_stiffness, axle: rear2, value: 5.0e5}
      expect:
        - {change: higher, axles: [front1, front2], change_of: total, tolerance_percent: 0.5}
        - {change: lower, axles: [rear1, rear2], change_of: total, tolerance_percent: 0.5}
    - name: tandem-heavy
      modify:
        - {name: roll_stiffness, axle: front1, value: 1.5e5}
        - {name: roll_stiffness, axle: front2, value: 1.5e5}
        - {name: roll_stiffness, axle: rear1, value: 9.5e5}
        - {name: roll_stiffness, axle: rear2, value: 9.5e5}
      expect:
        - {change: higher, axles: [rear1, rear2], change_of: total, tolerance_percent: 0.5}
        - {change: lower, axles: [front1, front2], change_of: total, tolerance_percent: 0.5}
