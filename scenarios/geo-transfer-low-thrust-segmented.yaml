# OPBURN (NASA TN D-7882) Table IV at T/W 0.1 (44 482 N), three burns, solved by the plain chain
# (costate estimate, omega, inverse square) with no continuation in thrust. Beyond the paper
# (its CONCLUSIONS, recommendations 1 and 3): the omega program with 16 segmented burns, each
# segment re-initializing omega and carrying correction kicks toward the inverse-square field,
# is accurate enough at this thrust to seed the inverse-square program, which the paper's
# single-segment omega solution was not (with --set options.omega_segments=1 --set
# options.omega_fallback_segments=0 the inverse-square stage does not converge, as the paper
# reports; with the default fallback the chain re-solves the omega program with 16 segments from
# that solution and converges). Two burns: --set burn_plan=two_burn.
name: geo-transfer-low-thrust-segmented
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
burn_plan: three_burn
burn_plans:
  # Table V's planner estimates (T/W 0.3) with every burn stretched about its midpoint
  # by 3, the thrust ratio (the same propellant for the same dV).
  two_burn:
    - {ignition_estimate_s: 150, cutoff_estimate_s: 2400, direction: posigrade}
    - {ignition_estimate_s: 20040, cutoff_estimate_s: 20880, direction: posigrade}
  three_burn:
    - {ignition_estimate_s: 840, cutoff_estimate_s: 1860, direction: posigrade}
    - {ignition_estimate_s: 10370, cutoff_estimate_s: 11240, direction: posigrade}
    - {ignition_estimate_s: 29400, cutoff_estimate_s: 30000, direction: posigrade}
stages: [costate_estimate, omega, inverse_square]
options:
  max_iterations: 1000
  omega_segments: 16  # --set options.omega_segments=1: the paper's omega program
  omega_fallback_segments: 16  # 0: no segmented fallback after a failed inverse-square stage
