name: leo-geo-two-burn-j2-from-file
description: The LEO-to-GEO walk-through with its patch points read from a CSV file (as another tool exports a guess) - two-burn transfer from a 300 km circular LEO to GEO radius in the two-body + J2 Earth model, with apse and altitude constraints (docs/methods-targeting.md, "Targeting problems of your own")
problem: two_level_targeter
case: custom
epoch: 2025-03-20T00:00:00 UTC
model:
  type: two_body_j2            # two_body, two_body_j2 (Earth J2 about the ICRF z axis) or cr3bp
  central_body: earth
  rel_tol: 1.0e-12
  abs_tol_m: 1.0e-6
vehicle:
  mass_kg: 2000
  isp_s: 320                   # impulsive propellant bookkeeping (rocket equation)
# Patch points from a file: states (and the maneuver points' outgoing velocities) in the CSV,
# what the targeter may change here, by point name.
patch_points:
  file: data/leo-geo-hohmann-sketch.csv      # relative to this file
  settings:
    LEO: {hold: [position, epoch]}
constraints:
# Point-wise constraints name their point (or give its index).
  - {type: fixed_velocity, point: LEO}              # leave the LEO state as given
  - {type: apse, point: burn-2}                     # burn 2 leaves on an apse (circularization)
  - {type: apse, point: geo-2}                      # and half a revolution later it is one again
  - {type: minimum_altitude, point: geo-2, altitude_km: 35786}   # at or above GEO altitude
  - {type: delta_v_sum, max_kmps: 4.0}              # Hohmann: 3.89 km/s
solver:
  max_iterations: 40
  velocity_tolerance_mps: 1.0e-4
  level1_position_tolerance_m: 1.0e-3
  weighting: minimum_norm
  position_scale_km: 1.0
  time_scale_s: 100.0         # an epoch shift of 100 s weighs as 1 km (orbit-scale arcs: the apse
                              # timing is cheaper to move in time than in position)
output:
  samples_per_arc: 40
