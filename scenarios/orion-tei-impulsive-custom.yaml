# The Orion impulsive TEI case (scenarios/orion-tei-impulsive.yaml) written as a user-posed
# problem (`case: custom`): the model, the patch points read from a file and the constraints by
# name. data/orion-tei-guess.csv is the guess the TEI generator builds from the named case's
# mission description, as `targetkit run scenarios/orion-tei-impulsive.yaml --out DIR` writes it
# (DIR/guess_points.csv); the constraints below are the ones the named case adds itself.
name: orion-tei-impulsive-custom
description: Orion TEI-1/2/3 from lunar orbit to entry interface as a custom problem (patch points from a file, constraints by name), Sun-Earth-Moon ephemeris model
problem: two_level_targeter
case: custom
epoch: 2024-04-04T15:30:00 TDT
model:
  type: ephemeris             # Sun-Earth-Moon point masses (ERFA Moon98 + Epv00)
  central_body: moon          # propagation centre: patch points are Moon-centred ICRF
  sun: true
  ephemeris: analytic
  ephemeris_cache_step_s: 900
  rel_tol: 1.0e-12
  abs_tol_m: 1.0e-7
vehicle:
  mass_kg: 20339.9
  isp_s: 326                  # impulsive propellant bookkeeping
patch_points:
  file: data/orion-tei-guess.csv
  settings:
    initial: {hold: [position, epoch]}   # the initial state: position and epoch held ...
constraints:
  - {type: fixed_velocity, point: initial, tolerance_mps: 1.0e-6}   # ... and its velocity fixed
  - {type: delta_v_sum, max_kmps: 1.40}
  - type: entry_interface     # at the last patch point (sec. IV terminal targets)
    point: entry-interface
    altitude_km: 121.92
    longitude_deg: 175.6365
    azimuth_deg: 49.3291
    flight_path_angle_deg: -5.86
    velocity: inertial
    altitude_tolerance_m: 1.0
    angle_tolerance_deg: 1.0e-5
solver:
  max_iterations: 60
  stall_iterations: 15
  max_backtracks: 10
  level1_max_iterations: 25
  velocity_tolerance_mps: 1.0e-3
  level1_position_tolerance_m: 1.0e-3
  level1_line_search: true
  position_scale_km: 1.0
  time_scale_s: 1.0
  weighting: local_lyapunov
output:
  samples_per_arc: 40
