# Rea & Bishop, "Fuel-optimal powered descent" section XII, variant of lunar-landing.yaml:
# nominal flight to the primary target with the corrected east range -11 120 m (ERRATA.md).
# Keys: docs/methods-sim.md.
name: lunar-landing-corrected
description: Rea & Bishop closed-loop lunar landing, primary target, corrected east range -11 120 m (ERRATA)
problem: landing_simulation
moon:                      # Table 4
  radius_km: 1737.4
  gm_km3ps2: 4902.8
  rotation_period_h: 655.728
initial_state:             # Table 1
  range_north_m: 3100
  range_east_m: -11120   # ERRATA.md correction of Table 1
  altitude_m: 6000
  speed_mps: 350
  flight_path_deg: -18.65
  azimuth_deg: 104
  convention: local_horizontal
primary_target:            # Table 2, primary
  latitude_deg: 58.9
  longitude_deg: 146.73
  altitude_m: 100
  altitude_rate_mps: -5
divert:                    # Table 2, divert (printed coordinates, ERRATA.md)
  enabled: false
  latitude_deg: 58.91649
  longitude_deg: 146.76298
  altitude_m: 100
  altitude_rate_mps: -5
  redesignation_range_m: 2000
vehicle:                   # Table 3
  thrust_accel_mps2: 5.5
guidance:                  # section XII, eq 109
  surface_gravity_mps2: 1.635
  centripetal_correction: true
  warm_start: false         # true: each call starts from the previous solution (certified answers only)
  period_s: 10
  open_loop_time_to_go_s: 10
  frame: vehicle_curvilinear  # or target_topocentric (docs/methods-sim.md, "Guidance frame")
simulation:
  step_s: 0.05
  max_time_s: 2000
  sample_interval_s: 0.5
tolerance:
  position_m: 1.0
  velocity_mps: 0.5
