# Minimum-propellant EM-1-like DRO mission (issue #14, docs/methods-optimization.md): the
# finite-burn mission of scenarios/earth-moon-dro-finite-burn.yaml, targeted, then optimized on
# the targeter's own discretization (Ipopt over the free patch-point positions and epochs, Level I
# re-solving every burn's angles and duration, exact first derivatives), the mission's
# constraints kept; the optimum polished and re-flown in one continuous propagation.
name: earth-moon-dro-finite-burn-optimal
description: EM-1-like translunar mission in the Earth-Moon CR3BP (York & Howell, Translunar Finite Burn Mission, Table 2) - an impulsive reference generated from the mission description (outbound powered flyby, DRO insertion, DRO coast, DRO departure, return powered flyby), then the finite-burn mission on split arcs from it (eq. 42), with apse and 100 km altitude constraints at both flybys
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
optimization:                  # docs/scenarios.md, "optimization"; SI units, converted to the CR3BP's
  objective: propellant
  max_iterations: 500
  tolerance: 1.0e-4
  dual_tolerance: 1.0e-4       # kg per variable unit
  constraint_tolerance: 0.1    # of each targeter row's tolerance
  position_scale_km: 100       # one variable unit of a position
  time_scale_s: 3600           # one variable unit of an epoch
  level1_position_tolerance_m: 1.0e-5   # 26 fm nondimensional: the optimum then re-flies within 1e-8
output:
  samples_per_arc: 40
