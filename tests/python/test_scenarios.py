"""A scenario solved through Python gives the command line's numbers to the last digit: the
whole result.json (less the wall time) equal, and the trajectory equal to trajectory.csv's 15
significant digits; a parameter study through overrides equals the runs with --set."""
import math

import numpy as np
import pytest

import targetkit
from conftest import run_cli, scenario

# Fast cases of several kinds (each well under a second on the command line, except the
# propagation's ~2 s): OPBURN multiburn, one guidance solution, the impulsive two-level
# targeter, the closed-loop landing, a CR3BP halo, a user-written targeting problem, a
# propagation.
CASES = [
    "geo-transfer.yaml",
    "powered-descent.yaml",
    "orion-tei-impulsive.yaml",
    "lunar-landing.yaml",
    "earth-moon-l2-halo.yaml",
    "leo-geo-two-burn-j2.yaml",
    "lunar-orbit-propagate.yaml",
]


def without_wall_time(doc):
    d = dict(doc)
    d.pop("wall_time_s")
    return d


def assert_trajectory_matches_csv(result, csv_text):
    lines = csv_text.splitlines()
    assert lines[0].split(",") == result.trajectory_columns
    table = result.trajectory_table
    assert table.shape == (len(lines) - 1, len(result.trajectory_columns))
    for i, line in enumerate(lines[1:]):
        fields = line.split(",")
        ours = ["" if not math.isfinite(v) else "%.15g" % v for v in table[i]]
        assert ours == fields, f"trajectory row {i}"


@pytest.mark.parametrize("name", CASES)
def test_solve_gives_the_cli_numbers(name, tmp_path):
    path = scenario(name)
    code, cli_doc, cli_csv, out = run_cli([path], tmp_path)
    assert cli_doc is not None, out
    result = targetkit.load(path).solve()
    assert code == (0 if result.converged else 1)
    assert without_wall_time(result.json) == without_wall_time(cli_doc)
    assert result.status == cli_doc["status"]
    assert result.total_dv_mps == cli_doc["total_dv_mps"]
    assert result.maneuvers == cli_doc["maneuvers"]
    assert result.block == cli_doc[cli_doc["problem"]]
    assert_trajectory_matches_csv(result, cli_csv)
    # history columns are numpy arrays of result.json's values
    if cli_doc["history"]:
        assert list(result.history["constraint_norm"]) == [
            h["constraint_norm"] for h in cli_doc["history"]]


def test_overrides_match_set(tmp_path):
    """--set and overrides= give the same result (the same --set text recorded)."""
    path = scenario("geo-transfer.yaml")
    code, cli_doc, _, out = run_cli([path, "--set", "burn_plan=three_burn"], tmp_path)
    assert code == 0, out
    result = targetkit.load(path, overrides={"burn_plan": "three_burn"}).solve()
    assert result.json["scenario"]["overrides"] == ["burn_plan=three_burn"]
    assert without_wall_time(result.json) == without_wall_time(cli_doc)
    assert len(result.maneuvers) == 3


def test_geo_parameter_study_matches_the_cli(tmp_path):
    """Sum of dV of the GEO transfer over two thrust values: Python overrides vs --set."""
    path = scenario("geo-transfer.yaml")
    problem = targetkit.load(path)
    study = {}
    for thrust in (133447, 160000):
        study[thrust] = problem.with_overrides({"vehicle.thrust_N": thrust}).solve()
    for thrust, result in study.items():
        out_dir = tmp_path / str(thrust)
        code, cli_doc, _, out = run_cli([path, "--set", f"vehicle.thrust_N={thrust}"], out_dir)
        assert code == 0, out
        assert result.converged
        assert result.total_dv_mps == cli_doc["total_dv_mps"]
        assert [m["dv_mps"] for m in result.maneuvers] == [m["dv_mps"] for m in
                                                           cli_doc["maneuvers"]]
    # the study says something: more thrust, shorter burns and less gravity loss
    assert study[160000].total_dv_mps < study[133447].total_dv_mps
    assert study[160000].maneuvers[0]["duration_s"] < study[133447].maneuvers[0]["duration_s"]


# scenarios/powered-descent.yaml's keys, as a dict
POWERED_DESCENT = {
    "name": "powered-descent",
    "description": "Rea & Bishop guidance solution from the Table 1 state, east range as printed",
    "problem": "powered_descent",
    "initial_state": {"range_north_m": 3100, "range_east_m": -21120, "altitude_m": 6000,
                      "speed_mps": 350, "flight_path_deg": -18.65, "azimuth_deg": 104},
    "target": {"position_m": [0, 0, 100], "velocity_mps": [0, 0, -5],
               "constrain_position": True},
    "gravity_mps2": 1.635,
    "thrust_accel_mps2": 5.5,
    "surface_z_m": 0,
    "samples": 201,
}


def test_dict_source_solves_like_the_file(tmp_path):
    """A scenario given as a dict solves to the file's numbers (all but the scenario's path
    and the hash of its text)."""
    path = scenario("powered-descent.yaml")
    _, cli_doc, cli_csv, _ = run_cli([path], tmp_path)
    result = targetkit.load(POWERED_DESCENT).solve()
    ours, theirs = without_wall_time(result.json), without_wall_time(cli_doc)
    assert ours.pop("scenario")["path"] == "<dict>"
    theirs.pop("scenario")
    assert ours == theirs
    assert_trajectory_matches_csv(result, cli_csv)


def test_trajectory_columns_are_numpy_arrays():
    result = targetkit.load(scenario("powered-descent.yaml")).solve()
    t = result.trajectory[result.trajectory_columns[0]]
    assert isinstance(t, np.ndarray) and t.dtype == np.float64
    assert len(t) == result.trajectory_table.shape[0] > 2
