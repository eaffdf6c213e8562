"""docs/python.md's worked example runs as printed and writes its figure."""
import os
import re
import subprocess
import sys

import targetkit

from conftest import ROOT


def example_code():
    text = (ROOT / "docs" / "python.md").read_text()
    section = text[text.index("## Worked example"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_worked_example_runs(tmp_path):
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")
    # the module this suite tests, wherever the example runs
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(targetkit.__file__)))
    p = subprocess.run([sys.executable, "-c", example_code()], cwd=tmp_path, env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, check=False)
    print(p.stdout)
    assert p.returncode == 0, p.stdout
    assert p.stdout.startswith("converged ")
    assert len(re.findall(r"^thrust .* sum dV ", p.stdout, re.M)) == 4
    png = tmp_path / "geo_thrust_study.png"
    assert png.stat().st_size > 10000
