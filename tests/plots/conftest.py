"""Tests of the plot scripts' data preparation (scripts/plotlib.py, scripts/plot*.py): what each
figure hands matplotlib, checked on small hand-made results, not on pixels.

ctest runs these as `plots_pytest` (tests/CMakeLists.txt); by hand:
    /usr/bin/python3 -m pytest tests/plots
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")

SCRIPTS = pathlib.Path(__file__).resolve().parents[2] / "scripts"
sys.path.insert(0, str(SCRIPTS))
