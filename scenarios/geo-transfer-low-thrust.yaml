# OPBURN (NASA TN D-7882) Table IV at T/W 0.1 (44 482 N), three burns: the case the paper could
# not converge with the inverse-square program (its omega solution was not a satisfactory
# starting iterate). Beyond the paper: the full chain (costate estimate, omega, inverse square)
# is run from Table V's planner estimates at T/W 0.3, then the thrust is stepped down to
# vehicle.thrust_N by inverse-square solves, each started from the last solution with the burns
# stretched about their midpoints (thrust_continuation). T/W 0.2: --set vehicle.thrust_N=88964;
# two burns: --set burn_plan=two_burn; towards the impulsive bound: --set vehicle.thrust_N=4448200;
# the omega program's solution at the thrust (the paper's omega columns): --set
# thrust_continuation.stage=omega (segmented: also --set options.omega_segments=16).
name: geo-transfer-low-thrust
problem: multiburn_optimization
epoch: 2000-01-01T12:00:00 TDB
central_body: {gm_m3ps2: 3.98602e14, radius_m: 6378137}
initial_state:
  radius_m: 6655965
  right_ascension_deg: -90
  declination_deg: 0
  speed_mps: 7738.64
  flight_path_angle_deg: 0
  azimuth_deg: 90
final_state:
  radius_m: 42164047
  right_ascension_deg: 180
  declination_deg: 0
  speed_mps: 3074.67
  flight_path_angle_deg: 0
  azimuth_deg: 61
vehicle: {thrust_N: 44482, isp_s: 420, mass_kg: 45360}
thrust_continuation: {start_thrust_N: 133447, step_ratio: 0.85, stage: inverse_square}
burn_plan: three_burn
burn_plans:
  # Planner's estimates for the start thrust (Table V, T/W 0.3; t2 of the two-burn plan as in
  # geo-transfer.yaml).
  two_burn:
    - {ignition_estimate_s: 900, cutoff_estimate_s: 1650, direction: posigrade}
    - {ignition_estimate_s: 20320, cutoff_estimate_s: 20600, direction: posigrade}
  three_burn:
    - {ignition_estimate_s: 1180, cutoff_estimate_s: 1520, direction: posigrade}
    - {ignition_estimate_s: 10660, cutoff_estimate_s: 10950, direction: posigrade}
    - {ignition_estimate_s: 29600, cutoff_estimate_s: 29800, direction: posigrade}
stages: [costate_estimate, omega, inverse_square]
options:
  max_iterations: 1000
  omega_segments: 1  # > 1: segmented omega arcs, e.g. --set options.omega_segments=16
