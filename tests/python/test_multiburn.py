"""targetkit.multiburn: OPBURN's chain (costate estimate, omega, inverse square, thrust
continuation) called with the problem's values. Checked against the command's
multiburn_optimization kind on the shipped scenarios with the same values: every field of
result.json (timing aside) and every trajectory.csv digit."""
import pytest

import targetkit
from conftest import run_cli, scenario

# scenarios/shuttle-aoa.yaml (NASA TN D-7882 Table I, ERRATA.md's corrections)
EARTH = {"gm": 3.98602e14, "body_radius_m": 6378137}
SHUTTLE = dict(
    initial_state={"radius_m": 6470763, "right_ascension_deg": 13.2, "declination_deg": 0,
                   "speed_mps": 7833.36, "flight_path_angle_deg": 0.2, "azimuth_deg": 90},
    final_state={"radius_m": 6490941, "right_ascension_deg": 258.5, "declination_deg": 0,
                 "speed_mps": 7818.12, "flight_path_angle_deg": -0.715, "azimuth_deg": 90},
    thrust_N=53378, isp_s=313.2, mass_kg=110239,
    burns=[{"ignition_estimate_s": 1, "cutoff_estimate_s": 95, "direction": "posigrade"},
           {"ignition_estimate_s": 2413, "cutoff_estimate_s": 2460, "direction": "retrograde"}],
    stages=["costate_estimate", "omega", "inverse_square"], name="shuttle-aoa",
    epoch="2000-01-01T12:00:00 TDB", **EARTH)

# scenarios/geo-transfer-low-thrust.yaml (Table IV at T/W 0.1, three burns, continuation from
# T/W 0.3)
GEO_LOW = dict(
    initial_state={"radius_m": 6655965, "right_ascension_deg": -90, "declination_deg": 0,
                   "speed_mps": 7738.64, "flight_path_angle_deg": 0, "azimuth_deg": 90},
    final_state={"radius_m": 42164047, "right_ascension_deg": 180, "declination_deg": 0,
                 "speed_mps": 3074.67, "flight_path_angle_deg": 0, "azimuth_deg": 61},
    thrust_N=44482, isp_s=420, mass_kg=45360,
    thrust_continuation={"start_thrust_N": 133447, "step_ratio": 0.85, "stage": "inverse_square"},
    burns=[{"ignition_estimate_s": 1180, "cutoff_estimate_s": 1520, "direction": "posigrade"},
           {"ignition_estimate_s": 10660, "cutoff_estimate_s": 10950, "direction": "posigrade"},
           {"ignition_estimate_s": 29600, "cutoff_estimate_s": 29800, "direction": "posigrade"}],
    stages=["costate_estimate", "omega", "inverse_square"],
    options={"max_iterations": 1000, "omega_segments": 1}, name="geo-transfer-low-thrust",
    epoch="2000-01-01T12:00:00 TDB", **EARTH)


def same_as_cli(tmp_path, file, result):
    code, doc, traj, out = run_cli([scenario(file)], tmp_path)
    assert code == 0, out
    assert result.converged
    for key in ("problem", "status", "message", "iterations", "history", "maneuvers",
                "total_dv_mps", "constraints", "warnings"):
        assert result.json[key] == doc[key], key
    assert result.block == doc["multiburn_optimization"]
    assert result.json["scenario"]["epoch"] == doc["scenario"]["epoch"]
    # trajectory.csv holds 15 significant digits
    lines = traj.splitlines()
    assert lines[0].split(",") == result.trajectory_columns
    assert len(lines) - 1 == len(result.trajectory_table)
    for line, row in zip(lines[1:], result.trajectory_table):
        assert line == ",".join(f"{v:.15g}" for v in row)
    return doc


def test_shuttle_abort_once_around_is_the_clis(tmp_path):
    r = targetkit.multiburn(**SHUTTLE)
    doc = same_as_cli(tmp_path, "shuttle-aoa.yaml", r)
    assert [s["stage"] for s in doc["multiburn_optimization"]["stages"]] == SHUTTLE["stages"]
    # the history holds every stage's iterations, in the chain's order
    notes = r.history["note"]
    assert [n for i, n in enumerate(notes) if i == 0 or notes[i - 1] != n] == SHUTTLE["stages"]


def test_low_thrust_geo_with_thrust_continuation_is_the_clis(tmp_path):
    r = targetkit.multiburn(**GEO_LOW)
    same_as_cli(tmp_path, "geo-transfer-low-thrust.yaml", r)
    steps = r.block["thrust_continuation"]
    assert steps[0]["thrust_N"] == GEO_LOW["thrust_continuation"]["start_thrust_N"]
    assert steps[-1]["thrust_N"] == GEO_LOW["thrust_N"] and steps[-1]["status"] == "converged"


def test_cartesian_states_and_defaults_are_the_librarys():
    # The defaults left out (declination 0, azimuth 90, the stage chain, direction posigrade)
    # give the same problem as the shuttle case written in full.
    short = dict(SHUTTLE)
    short["initial_state"] = {k: v for k, v in SHUTTLE["initial_state"].items()
                              if k not in ("declination_deg", "azimuth_deg")}
    short["burns"] = [{"ignition_estimate_s": 1, "cutoff_estimate_s": 95},
                      SHUTTLE["burns"][1]]
    del short["stages"]
    a = targetkit.multiburn(**SHUTTLE)
    b = targetkit.multiburn(**short)
    assert b.block == a.block
    # the initial state as 6 Cartesian numbers: the trajectory's first sample
    first = a.trajectory_table[0]
    c = targetkit.multiburn(**dict(SHUTTLE, initial_state=list(first[1:7])))
    assert c.converged and abs(c.total_dv_mps - a.total_dv_mps) < 1e-6


def test_not_converging_is_a_status_with_history():
    r = targetkit.multiburn(**dict(SHUTTLE, options={"max_iterations": 2}))
    assert r.status == "not_converged" and not r.converged
    assert len(r.history_records) > 0
    with pytest.raises(targetkit.NotSolvedError):
        r.raise_for_status()


def test_bad_input_names_the_argument():
    with pytest.raises(targetkit.InputError, match=r"burns\[1\]: missing key 'ignition_estim"):
        targetkit.multiburn(**dict(SHUTTLE, burns=[SHUTTLE["burns"][0],
                                                   {"ignition_s": 2413, "cutoff_s": 2460}]))
    with pytest.raises(targetkit.InputError, match=r"burns\[0\]: unknown key 'directon'"):
        targetkit.multiburn(**dict(SHUTTLE, burns=[dict(SHUTTLE["burns"][0], directon="vector"),
                                                   SHUTTLE["burns"][1]]))
    with pytest.raises(targetkit.InputError, match="initial_state: missing key 'speed_mps'"):
        targetkit.multiburn(**dict(SHUTTLE, initial_state={"radius_m": 6470763}))
    with pytest.raises(targetkit.InputError, match="options: unknown key 'max_iter'"):
        targetkit.multiburn(**dict(SHUTTLE, options={"max_iter": 3}))
    with pytest.raises(targetkit.InputError, match="start_thrust_N"):
        targetkit.multiburn(**dict(SHUTTLE, thrust_continuation={"step_ratio": 0.9}))
    with pytest.raises(targetkit.InputError, match="costate_estimate"):
        targetkit.multiburn(**dict(SHUTTLE, stages=["omega", "newton"]))
    with pytest.raises(ValueError, match="expected 6 numbers"):
        targetkit.multiburn(**dict(SHUTTLE, final_state=[1.0, 2.0]))
