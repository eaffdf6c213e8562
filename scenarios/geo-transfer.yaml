# OPBURN (NASA TN D-7882) Table IV: 278 km circular orbit to geosynchronous orbit with a 29 deg
# plane change, thrust 133 447 N (T/W 0.3). Table IV(b) also gives 88 964 N (T/W 0.2) and
# 44 482 N (T/W 0.1): --set vehicle.thrust_N=88964. Two or three burns:
# --set burn_plan=three_burn. The chain starts from the planner's estimates of Table V (switch
# times, all burns posigrade) through the costate estimate, the omega program and the
# inverse-square program.
#
# Table V's two-burn estimate prints t2 = 1050 s, but its own dV column (3163 m/s for burn 1)
# needs a 750 s burn at this thrust, i.e. t2 = 1650 s; from 900-1650 s the costate estimate
# gives sum dV 5480.8 m/s (Table V: 5485). 1650 s is used; from 1050 s the chain does not
# converge (docs/methods-opburn.md). For T/W 0.2 and 0.1 use geo-transfer-low-thrust.yaml
# (continuation in thrust).
name: geo-transfer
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
vehicle: {thrust_N: 133447, isp_s: 420, mass_kg: 45360}
burn_plan: two_burn
burn_plans:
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
