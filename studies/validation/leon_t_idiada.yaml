study: leon_t_idiada
description: >
  Validation of the friction-work wear model against measured tyre abrasion: the LEON-T abrasion
  tests on the IDIADA proving ground (RIVM's export, leon-t-idiada/, EUPL-1.2), a Ford Escape/Kuga
  (preset ford_kuga, front-wheel drive, 1644 kg) driving the rural, motorway and urban test sections.
  Per test and axle, the friction work per km (lateral; longitudinal from traction, braking, rolling
  resistance and drag) against the measured abrasion per wheel; one abrasion coefficient fitted on the
  logarithms, and cross-validated test by test. The core maneuver is the oval's banked bends
  (470 m radius) at the rural and motorway speeds.
vehicle:
  preset: ford_kuga
maneuver:
  kind: fixed_path
  radius: 470.0
  speeds_kmh: [60, 70, 80, 130]
abrasion_validation:
  data: leon-t-idiada
  lateral_limit: 4.0            # m/s^2: the linear tyre model's range; the turnovers are widened to it
  sensitivity_limits: [3.0, 4.0, 5.0, 6.0]
  slip_stiffness_per_load: 22.303   # PKX1 of the tyre file car_245_40R18.tir
  rolling_resistance: 0.009     # EU label class C (7.8-9.0 N/kN) of the tested tyres
  rotating_fraction: 0.14       # RIVM's constants: 0.13-0.15
  brake_front: 0.7              # estimate for a front-engined car
