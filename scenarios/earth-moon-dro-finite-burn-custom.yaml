# York & Howell's EM-1-like finite-burn DRO mission (scenarios/earth-moon-dro-finite-burn.yaml)
# written as a user-posed problem (`case: custom`): the CR3BP with the paper's Table 2
# constants, the 31 patch points with their four split arcs read from a file, and the
# constraints by name. data/dro-finite-guess.csv is the finite-burn guess the named case builds
# from its impulsive reference (eq. 42 durations, gamma = 0.45 pi, alpha and beta along each
# impulse, v+ = v-), as `targetkit run scenarios/earth-moon-dro-finite-burn.yaml --out DIR`
# writes it (DIR/guess_points.csv).
name: earth-moon-dro-finite-burn-custom
description: EM-1-like finite-burn DRO mission in the Earth-Moon CR3BP as a custom problem (patch points and split arcs from a file; fixed initial state, fixed final position, apse and 100 km altitude at both lunar flybys)
problem: two_level_targeter
case: custom
model:
  type: cr3bp
  system: earth-moon
  length_km: 384400           # York & Howell Table 2
  time_days: 4.3424798440226
  mu: 0.012150586550569
  rel_tol: 1.0e-13
  abs_tol_nd: 1.0e-13
vehicle:
  mass_kg: 25000              # the mass unit
engines:
  main: {thrust_N: 26700, isp_s: 316, g0_mps2: 9.80665}   # T_max; T = T_max sin^2(gamma)
patch_points:
  file: data/dro-finite-guess.csv
  settings:
    departure: {hold: [position, epoch]}   # an in-flight spacecraft after TLI
    arrival: {hold: [position]}            # the target line at re-entry: velocity free
constraints:
  - {type: fixed_velocity, point: departure, which: outgoing}
  # Apse at both flybys: (rho - r_M).v = |rho - r_M| |v| sin(0.001 deg) with the perilune
  # radius 1837.4 km and each flyby's speed (nondimensional).
  - {type: apse, point: OPF, tolerance: 1.871e-7}
  - {type: apse, point: RPF, tolerance: 2.016e-7}
  - {type: minimum_altitude, point: OPF, altitude_nd: 2.6014568158168577e-4, tolerance_nd: 1.0e-8}   # 100 km
  - {type: minimum_altitude, point: RPF, altitude_nd: 2.6014568158168577e-4, tolerance_nd: 1.0e-8}   # 100 km
solver:
  max_iterations: 40
  level1_max_iterations: 40
  velocity_tolerance_nd: 1.0e-6        # York & Howell
  level1_position_tolerance_nd: 1.0e-8
  weighting: minimum_norm
output:
  samples_per_arc: 40
