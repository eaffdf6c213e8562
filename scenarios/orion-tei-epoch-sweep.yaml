# Sweep of scenarios/orion-tei-impulsive.yaml (Scarritt, Marchand & Weeks sec. IV.A) over the
# departure epoch: the impulsive three-burn TEI generated and targeted at each epoch, six hours
# apart over a day, one row per point in sweep.csv (issue 16). A point that does not converge is
# recorded with its status and the sweep goes on. Block keys: docs/scenarios.md, "Sweeps".
name: orion-tei-epoch-sweep
description: Orion TEI-1/2/3 from lunar orbit to entry interface, two-level targeter, Sun-Earth-Moon ephemeris model
problem: two_level_targeter
case: trans_earth_injection
epoch: 2024-04-04T15:30:00 TDT
model:
  central_body: moon          # propagation centre (moon or earth)
  sun: true                   # Sun as a third body (the Earth always is, or the Moon)
  ephemeris: analytic         # ERFA Moon98 + Epv00
  ephemeris_cache_step_s: 900 # Hermite cache nodes; 0 evaluates ERFA at every step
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
reflight: false               # true: re-fly the answer on the uncached ephemeris (+0.13 s)
output:
  samples_per_arc: 40
sweep:
  points:
    - {epoch: "2024-04-04T03:30:00 TDT"}
    - {epoch: "2024-04-04T09:30:00 TDT"}
    - {epoch: "2024-04-04T15:30:00 TDT"}   # the paper's
    - {epoch: "2024-04-04T21:30:00 TDT"}
    - {epoch: "2024-04-05T03:30:00 TDT"}
  columns:
    - maneuvers[0].dv_mps
    - maneuvers[1].dv_mps
    - maneuvers[2].dv_mps
