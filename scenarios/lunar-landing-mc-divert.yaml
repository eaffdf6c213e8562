# Rea & Bishop, "Fuel-optimal powered descent" section XII, variant of lunar-landing.yaml:
# 100 dispersed flights with divert (same dispersed states as lunar-landing-mc.yaml), Table 1 as printed.
# Keys: docs/methods-sim.md.
name: lunar-landing-mc-divert
description: Rea & Bishop Monte Carlo (100 runs, Table 5 dispersions) of the closed-loop lunar landing redesignated to the divert site at 2 km range (section XII.C), Table 1 as printed
problem: landing_monte_carlo
moon:                      # Table 4
  radius_km: 1737.4
  gm_km3ps2: 4902.8
  rotation_period_h: 655.728
initial_state:             # Table 1
  range_north_m: 3100
  range_east_m: -21120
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
  enabled: true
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
  sample_interval_s: 1.0
tolerance:
  position_m: 1.0
  velocity_mps: 0.5
monte_carlo:
  runs: 100                # section XII: 100 dispersed trajectories
  seed: 1                  # same seed -> same dispersed states for primary and divert
  threads: 0               # 0: all cores
  plot_runs: 100           # dispersed trajectories written to trajectory.csv for the plots
  dispersions:             # Table 5, uniform half-widths about the initial_state values
    range_north_m: 500
    range_east_m: 500
    altitude_m: 100
    speed_mps: 5
    flight_path_deg: 0.25
    azimuth_deg: 0.25
