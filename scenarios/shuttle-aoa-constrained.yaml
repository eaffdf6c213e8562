# OPBURN (NASA TN D-7882) Table I, second final state (Table III): unconstrained, the optimal
# initial coast is negative; the penalty function of eq A1 (k = 2501) keeps it nonnegative.
# Run unconstrained with --set constraints.initial_coast_nonnegative=false. Speeds from Table I's
# English column (25 700 ft/s), as in shuttle-aoa.yaml.
name: shuttle-aoa-constrained
problem: multiburn_optimization
epoch: 2000-01-01T12:00:00 TDB
central_body: {gm_m3ps2: 3.98602e14, radius_m: 6378137}
initial_state:
  radius_m: 6470763
  right_ascension_deg: 13.2
  declination_deg: 0
  speed_mps: 7833.36
  flight_path_angle_deg: 0.2
  azimuth_deg: 90
final_state:
  radius_m: 6490941
  right_ascension_deg: 261.5
  declination_deg: 0
  speed_mps: 7833.36
  flight_path_angle_deg: -0.815
  azimuth_deg: 90
vehicle: {thrust_N: 53378, isp_s: 313.2, mass_kg: 110239}
burns:
  - {ignition_estimate_s: 1, cutoff_estimate_s: 95, direction: posigrade}
  - {ignition_estimate_s: 2413, cutoff_estimate_s: 2460, direction: retrograde}
constraints:
  initial_coast_nonnegative: true
stages: [costate_estimate, omega, inverse_square]
