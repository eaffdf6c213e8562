name: earth-moon-l1-l2-low-thrust
description: Low-thrust transfer from an L1 to an L2 planar Lyapunov orbit in the Earth-Moon CR3BP on thrust and coast arcs (York & Howell, L1-to-L2 transfer, Table 1); guess from the orbits' manifolds joined by a thrust bridge, then re-targeted with thrust directions arc-constant in the rotating frame, minimum-norm and LLE-weighted
problem: two_level_targeter
case: l1_l2_low_thrust
system:                       # York & Howell Table 1
  length_km: 381218.6885503592
  time_days: 4.2886837354572
  mu: 0.012150584270572
vehicle:
  mass_kg: 1000
  isp_s: 2000
  thrust_N: 0.2               # T_max; thrust T = T_max sin^2(gamma)
  g0_mps2: 9.80665
orbits:
  l1_jacobi: 3.15             # departure L1 Lyapunov orbit
  l2_jacobi: 3.10             # arrival L2 Lyapunov orbit (higher energy: the thrust raises it)
guess:
  patch_points: 53            # as the paper's guess
  phases: 120                 # orbit phases sampled for the manifold cuts at x = 1 - mu
  manifold_offset_nd: 1.0e-5  # step off each orbit along its eigenvector (3.8 km)
  max_manifold_time_nd: 8
  bridge_arcs: 24             # thrust arcs joining the two manifold arcs across the cut
  bridge_time_nd: 3.0         # 12.9 days
  initial_gamma_rad: 0.35     # throttle the bridge solve starts from
solver:
  max_iterations: 40
  velocity_tolerance_nd: 1.0e-6        # York & Howell
  level1_position_tolerance_nd: 1.0e-8
output:
  samples_per_arc: 20
