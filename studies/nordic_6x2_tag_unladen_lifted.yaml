study: nordic_6x2_tag_unladen_lifted
description: >
  The Nordic 6x2 truck unit of nordic_6x2_tag.yaml unladen (11 t, an estimate: front 5.6 t, drive
  3.9 t, tag 1.5 t with the tag down) with its tag axle lifted, as such trucks drive empty: the tag
  carries no load and wears nothing, and the front and drive axles take the whole weight by statics
  (front 5.08 t, drive 5.92 t). Tread life per axle on a 200 m circle at 20-100 km/h, under the linear
  tyre (each axle's 315/80R22.5 file linearised at its load with the tag lifted).
vehicle:
  preset: nordic_6x2_tag
  mass: 11000.0
  yaw_inertia: 140000.0    # kg m^2, the laden preset's scaled by mass (estimate)
  cg_height: 1.1           # m, unladen (estimate)
  axle_overrides:          # x from the unladen CG, 2.099 m behind the front axle (loads 5.6 / 3.9 / 1.5 t)
    front: {x: 2.0993, load: 54936.0}
    drive: {x: -1.8007, load: 38259.0}
    tag: {x: -3.1507, load: 14715.0, lifted: true}
maneuver:
  kind: fixed_path
  radius: 200.0
  speeds_kmh: [20, 40, 60, 80, 100]
objective:
  measure: tread_life
wear: {}
