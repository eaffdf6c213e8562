"""Shared helpers of the Python module's tests: the repository, the built command, a CLI run.

ctest runs these as `python_pytest` with PYTHONPATH=build/python and TARGETKIT_CLI set
(python/CMakeLists.txt); by hand:
    PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python
"""
import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli_path():
    return os.environ.get("TARGETKIT_CLI", str(ROOT / "build" / "targetkit"))


def run_cli(args, out_dir):
    """`targetkit run ARGS --out out_dir --quiet` (argument vector, no shell); returns
    (exit code, result.json as a dict, trajectory.csv text)."""
    p = subprocess.run([cli_path(), "run", *args, "--out", str(out_dir), "--quiet"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, check=False)
    doc = json.loads((out_dir / "result.json").read_text()) if (out_dir / "result.json").exists() \
        else None
    traj = (out_dir / "trajectory.csv").read_text() if (out_dir / "trajectory.csv").exists() \
        else None
    return p.returncode, doc, traj, p.stdout


def check_cli(args):
    """`targetkit check ARGS` (argument vector); returns (exit code, stdout + stderr)."""
    p = subprocess.run([cli_path(), "check", *args], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, check=False)
    return p.returncode, p.stdout


def scenario(name):
    return str(ROOT / "scenarios" / name)


@pytest.fixture(scope="session", autouse=True)
def _built_cli():
    if not pathlib.Path(cli_path()).exists():
        pytest.fail(f"the command {cli_path()} is not built (cmake --build build)")
