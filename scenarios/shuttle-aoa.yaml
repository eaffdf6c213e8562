# OPBURN (McAdoo, Jezewski & Dawkins, NASA TN D-7882) Table I, first final state: Shuttle
# abort-once-around from main-engine cutoff to entry interface with two OMS burns, formulated in
# the equatorial plane as the paper does. Final radius 6 490 941 m and initial flight-path
# angle 0.2 deg per ../shared/papers/ERRATA.md. Speeds from Table I's English column (25 700 and
# 25 650 ft/s; the metric column rounds them to 7833 and 7818 m/s, which gives a sum dV 0.4 m/s
# higher: --set initial_state.speed_mps=7833 --set final_state.speed_mps=7818). Burn estimates
# and directions of Table II.
name: shuttle-aoa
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
  right_ascension_deg: 258.5
  declination_deg: 0
  speed_mps: 7818.12
  flight_path_angle_deg: -0.715
  azimuth_deg: 90
vehicle: {thrust_N: 53378, isp_s: 313.2, mass_kg: 110239}
burns:
  - {ignition_estimate_s: 1, cutoff_estimate_s: 95, direction: posigrade}
  - {ignition_estimate_s: 2413, cutoff_estimate_s: 2460, direction: retrograde}
stages: [costate_estimate, omega, inverse_square]
