# Minimum-propellant DRO mission at the lowest thrust the continuation reaches (issue #14,
# docs/methods-optimization.md): the continuation of scenarios/earth-moon-dro-continuation.yaml,
# then its last (lowest-thrust) member optimized on its own discretization at the member's own
# flight time (hold_arrival_epoch), re-solved, re-flown and polished.
# STATUS (measured, docs/validation.md): at 49.71 N (194 patch points, 587 variables, 583 rows)
# Ipopt stops at its acceptable level after 121 iterations, 2606.499 -> 2606.490 kg; least-squares
# multipliers certify the point (dual infeasibility 2.2e-8 kg per variable unit against Ipopt's
# own 1.25e-3; docs/methods-optimization.md, "Least-squares multipliers"); the run exits 0.
# result.json's arrival_sensitivity_kg_per_h is -9.44: each hour of later arrival would save
# about 9.4 kg, so the free-time optimum lies later. With the arrival free
# (`--set optimization.hold_arrival_epoch=false`) Ipopt crawls towards it and stops at its
# 500-iteration limit (exits 1); the targeter does not re-converge the member even 1 h later
# (arrival_epoch_shift_s). The members' DRO coast points are no longer named dro-<j>, so hold_dro
# holds nothing here.
name: earth-moon-dro-continuation-optimal
description: The EM-1-like finite-burn DRO mission (earth-moon-dro-finite-burn.yaml), then its Isp continuation from 500 to 3000 s and its thrust continuation from 26.7 kN down to the 75 N milestone and on towards 10 N, with step control and automatic arc refinement (York & Howell, Thrust Parameter Continuation)
problem: two_level_targeter
case: dro_mission
system:                        # York & Howell Table 2
  length_km: 384400
  time_days: 4.3424798440226
  mu: 0.012150586550569
vehicle:
  mass_kg: 25000
  isp_s: 316
  thrust_N: 26700              # T_max; thrust T = T_max sin^2(gamma)
  g0_mps2: 9.80665
mission:
  dro_x_km: 70000              # DRO's x-axis crossing beyond the Moon, from the Moon's centre
  flyby_altitude_km: 100       # OPF and RPF perilune altitude
  tli_altitude_km: 185         # perigee of the outbound arc (trans-lunar injection)
  departure_delay_days: 0.25   # the fixed initial state: 6 h after the TLI perigee
  dro_extra_revolutions: 0
guess:
  dri_phases: 48               # DRO phases tried for the insertion point
  max_leg_days: 12
  outbound_arcs: 6             # departure -> OPF
  transfer_arcs: 6             # OPF -> DRI
  dro_arcs: 6                  # DRI -> DRD
  initial_gamma_rad: 1.4137166941154069   # 0.45 pi
solver:
  max_iterations: 40
  velocity_tolerance_nd: 1.0e-6          # York & Howell
  level1_position_tolerance_nd: 1.0e-8
  apse_tolerance_deg: 0.001              # flight-path angle at OPF and RPF
optimization:                  # docs/scenarios.md, case dro_mission; SI units
  from: lowest_thrust          # the continuation's last member (mission: the 26.7 kN mission)
  objective: propellant
  max_iterations: 500
  tolerance: 1.0e-4
  dual_tolerance: 1.0e-4       # kg per variable unit
  constraint_tolerance: 0.1
  position_scale_km: 100
  time_scale_s: 3600
  level1_position_tolerance_m: 1.0e-6   # at 1e-5 m: 500 iterations, not converged (2611.26 kg)
  hold_arrival_epoch: true     # the fixed-time problem, at the member's own flight time
  fix_thrust_junction_epochs: true   # near-null directions of the piecewise-constant controls
output:
  samples_per_arc: 40
continuation:
  isp_s: [500, 1000, 1500, 2000, 2500, 3000]   # at 26.7 kN, the paper's steps
  thrust_milestone_N: 75       # the paper's lowest thrust
  thrust_floor_N: 10           # how far below it to try
  first_step: 0.3              # first relative thrust step
  largest_step: 0.5
  smallest_step: 0.001         # below this a failing step triggers a repair
  max_iterations: 15           # per member, as the paper
  split_fill: 0.9
  max_burn_turn_deg: 180       # no halving by turn angle (halving only as a repair)
  min_burn_arc_hours: 2
  max_refinements: 3           # rounds of halving every burn before giving up at one thrust
  burn_axes: vnb               # burn angles held in VNB axes about the Moon along the family
  keep_apse: true              # OPF and RPF burns keep starting at their perilunes
  velocity_design: false       # v+ designed only at thrust arcs and inserted points
