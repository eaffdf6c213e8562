# York & Howell's L1-to-L2 low-thrust transfer (scenarios/earth-moon-l1-l2-low-thrust.yaml)
# written as a user-posed problem (`case: custom`): the CR3BP with the paper's Table 1
# constants, the 53 patch points with their 24 thrust arcs read from a file, and the constraints
# by name. data/l1-l2-guess.csv is the guess the named case's generator builds (manifold arcs of
# the two Lyapunov orbits joined by thrust arcs whose angles are arc-constant in the inertial
# frame), as `targetkit run scenarios/earth-moon-l1-l2-low-thrust.yaml --out DIR` writes it
# (DIR/guess_points.csv). `burn_axes: model` holds the same angles in the rotating frame, which
# opens discontinuities at the patch points, and the targeter closes them: the paper's
# procedure, the named case's rotating minimum-norm stage.
name: earth-moon-l1-l2-low-thrust-custom
description: L1-to-L2 low-thrust transfer in the Earth-Moon CR3BP as a custom problem (patch points and thrust arcs from a file, angles held in the rotating frame, boundary velocities fixed)
problem: two_level_targeter
case: custom
model:
  type: cr3bp
  system: earth-moon
  length_km: 381218.6885503592  # York & Howell Table 1
  time_days: 4.2886837354572
  mu: 0.012150584270572
  rel_tol: 1.0e-13
  abs_tol_nd: 1.0e-13
vehicle:
  mass_kg: 1000               # the mass unit
engines:
  electric: {thrust_N: 0.2, isp_s: 2000, g0_mps2: 9.80665}   # T_max; T = T_max sin^2(gamma)
patch_points:
  file: data/l1-l2-guess.csv
  burn_axes: model            # the file's angles, now arc-constant in the rotating frame
  settings:
    P0: {hold: [position, epoch]}   # leaves the L1 orbit's unstable manifold here
    P52: {hold: [position]}         # arrives on the L2 orbit's stable manifold here
constraints:
  - {type: fixed_velocity, point: P0, which: outgoing}    # v1,d- - v1+ = 0
  - {type: fixed_velocity, point: P52, which: incoming}   # vk- - vk,d+ = 0
solver:
  max_iterations: 40
  level1_max_iterations: 40
  velocity_tolerance_nd: 1.0e-6        # York & Howell
  level1_position_tolerance_nd: 1.0e-8
  weighting: minimum_norm
output:
  samples_per_arc: 20
