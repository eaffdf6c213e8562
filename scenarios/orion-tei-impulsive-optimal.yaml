# Minimum-ΔV-sum Orion TEI (issue #14, docs/methods-optimization.md): the impulsive case below,
# targeted, then optimized on the targeter's own discretization (Ipopt, exact first derivatives),
# re-flown on the uncached ephemeris and certified by Lawden's primer vector.
# Orion trans-Earth injection from lunar orbit, impulsive three-burn case of Scarritt, Marchand
# & Weeks, "An Autonomous Onboard Targeting Algorithm Using Finite Thrust Maneuvers", sec. IV.A
# (initial state, epoch, vehicle and entry targets from sec. IV; ΔV-sum limit 1.40 km/s).
# The paper started from an optimized 12-point trajectory that is not published; the patch
# points here come from the patched-conic guess generator (docs/methods-targeting.md).
name: orion-tei-impulsive-optimal
description: Orion TEI-1/2/3 minimum delta-v sum, targeter then Ipopt on its discretization, Sun-Earth-Moon ephemeris model
problem: two_level_targeter
case: trans_earth_injection
epoch: 2024-04-04T15:30:00 TDT
model:
  central_body: moon          # propagation centre (moon or earth)
  sun: true                   # Sun as a third body (the Earth always is, or the Moon)
  ephemeris: analytic         # ERFA Moon98 + Epv00
  ephemeris_cache_step_s: 300 # Hermite cache nodes (900 s is too coarse for the optimized
                              # low-perilune plan: docs/methods-optimization.md)
  rel_tol: 1.0e-12
  abs_tol_m: 1.0e-7
initial_state:                # sec. IV, J2000 Moon-centred inertial
  center: moon
  frame: icrf
  position_km: [-1236.7970783385588, 1268.1142350088496, 468.38317094160635]
  velocity_kmps: [0.0329108058365355, 0.589269803607714, -1.528058717568413]
vehicle:
  mass_kg: 20339.9
  isp_s: 326                  # main engine, for the impulsive propellant bookkeeping
maneuvers:
  count: 3                    # TEI-1, TEI-2, TEI-3
  tei1_delay_min: 20          # rough TEI-1 ignition after the epoch (the paper's first patch
                              # point is 20 min before TEI-1)
  tei1_search_min: 60         # searched within +-60 min (covers one lunar-orbit period)
  intermediate_apoapsis_km: 20000
  search_apoapsis: true       # also 0.5, 0.75, 1.5, 2 x that radius
return:
  tof_days: 3.5               # rough TEI-3 to entry time of flight
  departure_leg_h: 12         # Moon-centred hyperbola before the Earth-centred conic
patch_points:
  lunar_arc: 2
  departure: 2
  return: 3
constraints:
  entry_interface:            # sec. IV terminal targets
    altitude_km: 121.92
    longitude_deg: 175.6365
    azimuth_deg: 49.3291
    flight_path_angle_deg: -5.86
    velocity: inertial
    altitude_tolerance_m: 1.0
    angle_tolerance_deg: 1.0e-5
  delta_v_sum_max_kmps: 1.40
solver:
  max_iterations: 60
  stall_iterations: 15
  velocity_tolerance_mps: 1.0e-3
  level1_position_tolerance_m: 1.0e-3
  level1_line_search: true
  position_scale_km: 1.0
  time_scale_s: 1.0
  weighting: local_lyapunov  # York & Howell eq. 40-41 (minimum_norm: plain eq. 37 with W = I)
reflight: false               # the optimized plan is re-flown on the uncached ephemeris anyway
optimization:                 # docs/methods-optimization.md, "Scenario block"
  objective: delta_v_sum
  max_iterations: 1000        # per Ipopt solve
  tolerance: 1.0e-4           # Ipopt tol (scaled overall NLP error)
  dual_tolerance: 1.0e-4      # m/s per km and per s
  constraint_tolerance: 0.1   # of each targeter tolerance
  fix_coast_epochs: true      # coast-point epochs are null directions: held
  epoch_separation_s: 600     # maneuver epochs >= 10 min from their held neighbours
  respreads: 5                # a maneuver epoch at its bound: re-spread the coast points, again
  condense_coast_points: true # coast, first-maneuver and entry points eliminated by their rows
                              # (Newton inside each evaluation): 9 variables instead of 46
  curvature_scaling: true     # units from the curvature of the impulses' |ΔV| at the start
  hessian_initial_value: 1    # one m/s per unit² in those units
  hessian: dense_bfgs         # a dense damped BFGS matrix as Ipopt's Hessian (9 variables)
  min_lunar_altitude_km: 90
output:
  samples_per_arc: 40
