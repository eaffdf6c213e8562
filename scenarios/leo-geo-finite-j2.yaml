name: leo-geo-finite-j2
description: The LEO-to-GEO walk-through with finite burns on a 10 kN engine (Isp 320 s) instead of impulses - two-burn transfer from a 300 km circular LEO to GEO radius in the two-body + J2 Earth model, with apse and altitude constraints (docs/methods-targeting.md, "Targeting problems of your own")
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
engines:
  main: {thrust_N: 10000, isp_s: 320}
# Patch points: a Hohmann sketch (two-body, equatorial); the J2 model and the targeter move them.
patch_points:
  - name: LEO
    t_s: 0.000
    position_km: [6678.137000, 0.000000, 0.000000]
    velocity_kmps: [-0.000000, 7.725760, 0.000000]
    hold: [position, epoch]
  - name: burn-1
    t_s: 1031.022
    position_km: [2464.861872, 6206.606943, 0.000000]
    velocity_kmps: [-7.180260, 2.851534, 0.000000]
    burn:                      # seeded from the impulse: duration by the rocket equation, centred
      engine: main
      duration_s: 337.956
      direction: [-0.929392, 0.369094, 0.000000]   # along the velocity, inertially fixed
  - name: transfer-1
    t_s: 2013.432
    position_km: [-6435.163823, 5488.235150, 0.000000]
    velocity_kmps: [-8.016204, -3.698158, 0.000000]
  - name: transfer-2
    t_s: 4391.844
    position_km: [-17065.357697, -6056.828640, 0.000000]
    velocity_kmps: [-2.234234, -4.765528, 0.000000]
  - name: burn-2
    t_s: 20136.140
    position_km: [-7654.309245, -41463.583803, 0.000000]
    velocity_kmps: [1.581120, -0.291880, 0.000000]
    burn:
      engine: main
      duration_s: 108.183
      direction: [0.983384, -0.181536, 0.000000]
  - name: geo-1
    t_s: 41731.254
    position_km: [41463.583803, -7654.309245, 0.000000]
    velocity_kmps: [0.558161, 3.023573, 0.000000]
  - name: geo-2
    t_s: 63272.277
    position_km: [7654.309245, 41463.583803, 0.000000]
    velocity_kmps: [-3.023573, 0.558161, 0.000000]
constraints:
  - {type: fixed_velocity, point: 0}                # leave the LEO state as given
  - {type: apse, point: 6}                          # half a GEO period after burn 2: an apse
  - {type: minimum_altitude, point: 6, altitude_km: 35786}   # at or above GEO altitude
  - {type: delta_v_sum, max_kmps: 4.0}              # Hohmann: 3.89 km/s impulsive
  - {type: propellant, max_kg: 1500}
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
