study: truck_8x4_turning_circle
description: >
  The steering relation of axle front2 of the 8x4 rigid truck (32 t laden) that keeps the most worn
  axle's tyres longest on a 200 m circle at 20-100 km/h, with the EU manoeuvrability requirement as
  a constraint: the body must turn within a 12.5 m outer radius (Council Directive 96/53/EC, Annex I,
  1.5; the wall-to-wall turning circle at full lock, docs/vehicle-geometry.md). A second axle steered
  harder than the ratio of the locks (28.37/39.0) reaches its own lock first and widens the circle.
vehicle:
  preset: truck_8x4_laden
maneuver:
  kind: fixed_path
  radius: 200.0          # m
  speeds_kmh: [20, 40, 60, 80, 100]
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
  constraints:
    - {metric: turning_circle, max: 12.5}   # m, wall to wall
objective:
  measure: max_axle
