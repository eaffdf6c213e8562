# Sweep of scenarios/geo-transfer.yaml (OPBURN, NASA TN D-7882 Table IV): total dV over thrust
# 44.5-200 kN (T/W 0.1-0.45) with two and three burns; each point is the GEO transfer with
# --set vehicle.thrust_N=... --set burn_plan=..., one row per point in sweep.csv, each solved
# point's files under points/NNN/. Every point starts from the same Table V switch-time
# estimates, made for 133 447 N: the 44.5 and 89 kN points do not converge from them (exit 1;
# geo-transfer-low-thrust.yaml reaches T/W 0.1 by continuation in thrust) and at 200 kN the
# two-burn estimate needs more propellant than the vehicle has (bad input, exit 2). Such points
# are recorded with their status, exit code and message and the sweep goes on.
# Block keys: docs/scenarios.md, "Sweeps".
name: geo-transfer-sweep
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
sweep:
  grid:                       # every combination; the last key varies fastest
    vehicle.thrust_N: [44482, 88964, 133447, 200000]
    burn_plan: [two_burn, three_burn]
  columns:                    # result.json values tabulated per point (dotted paths)
    - maneuvers[0].dv_mps
    - maneuvers[0].duration_s
