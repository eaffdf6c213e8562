"""Errors through Python: bad input is targetkit.InputError (a ValueError) with the command
line's message and its file, line and key; a solve that does not converge is a result with
its status, or NotSolvedError on request."""
import pytest

import targetkit
from conftest import check_cli, run_cli, scenario

LEO = """name: leo
problem: propagate
epoch: 2024-01-01T00:00:00 UTC
model:
  type: two_body
  central_body: earth
initial_state:
  position_km: [7000, 0, 0]
  velocity_kmps: [0, 7.54605323053998, 0]
duration_s: 600
sampels: 50
"""


def cli_error(args):
    code, out = check_cli(args)
    assert code == 2, out
    line = [ln for ln in out.splitlines() if ln.startswith("error: ")]
    assert line, out
    return line[0][len("error: "):]


def test_input_error_is_a_value_error_with_the_cli_message(tmp_path):
    path = tmp_path / "leo.yaml"
    path.write_text(LEO)
    with pytest.raises(targetkit.InputError) as e:
        targetkit.load(str(path))
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli_error([str(path)])
    assert "unknown key 'sampels': did you mean 'samples'?" in str(e.value)
    assert e.value.file == str(path)
    assert e.value.line == 11
    assert e.value.key == "sampels"


def test_bad_override_names_the_key_and_no_line():
    path = scenario("powered-descent.yaml")
    with pytest.raises(targetkit.InputError) as e:
        targetkit.load(path, overrides={"samples": 1})
    assert str(e.value) == cli_error([path, "--set", "samples=1"])
    assert "--set samples" in str(e.value)
    assert e.value.key == "samples"
    assert e.value.line is None


def test_dict_errors_name_the_dict():
    with pytest.raises(targetkit.InputError) as e:
        targetkit.load({"name": "x", "problem": "propagte"})
    assert e.value.file == "<dict>"
    assert e.value.key == "problem"
    assert e.value.line == 3  # json.dumps(indent=2): "{", "name", "problem"
    assert "did you mean 'propagate'?" in str(e.value)


def test_not_converged_is_a_status(tmp_path):
    path = scenario("geo-transfer.yaml")
    sets = {"options.max_iterations": 5}
    result = targetkit.load(path, overrides=sets).solve()
    code, cli_doc, _, _ = run_cli([path, "--set", "options.max_iterations=5"], tmp_path)
    assert code == 1
    assert result.status == cli_doc["status"] == "not_converged"
    assert not result.converged
    with pytest.raises(targetkit.NotSolvedError) as e:
        result.raise_for_status()
    assert e.value.result is result
    with pytest.raises(targetkit.NotSolvedError):
        targetkit.load(path, overrides=sets).solve(check=True)


def test_check_and_resolve():
    problem = targetkit.load(scenario("powered-descent.yaml"))
    assert problem.check() == []
    first = problem.solve()
    second = problem.solve()  # loaded again: the same numbers
    assert first.total_dv_mps == second.total_dv_mps
    assert first.block == second.block


def test_version():
    assert targetkit.__version__.count(".") == 2


def test_a_sweep_is_for_the_command_line():
    with pytest.raises(targetkit.InputError) as e:
        targetkit.load(scenario("geo-transfer-sweep.yaml"))
    assert e.value.key == "sweep"
    assert "runs through `targetkit run`" in str(e.value)
