"""Figure 1 set of Rea & Bishop (section XII) for a `landing_monte_carlo` result: the nominal
flight (red), the nominal flight to the primary target in a divert run (dashed cyan) and the
dispersed runs written to trajectory.csv (blue), plus histograms of the final errors from
runs.csv. Called by scripts/plot.py as plot(dir, result_json_dict, columns_dict).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotlib as pl  # noqa: E402


FINAL_STATE = [("total_range_m", "final total range [m]"),
               ("altitude_m", "final geocentric altitude [m]"),
               ("altitude_rate_mps", "final altitude rate [m/s]"),
               ("horizontal_speed_mps", "final horizontal speed [m/s]"),
               ("time_of_flight_s", "time of flight [s]"),
               ("performance_index_mps", "performance index [m/s]")]


def draw_final_errors(d, name, rows):
    """final_errors.png: a histogram per final-state column of the completed runs of runs.csv,
    with few enough ticks that long numbers do not run into each other."""
    fig, axes = plt.subplots(3, 2, figsize=(10, 10))
    for ax, (k, label) in zip(axes.flat, FINAL_STATE):
        ax.hist([float(r[k]) for r in rows], bins=30, color="tab:blue")
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        ax.grid(True, lw=0.3)
        pl.readable_ticks(ax, nbins=4, which="x")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # run counts
    fig.suptitle(f"{name}: final state of {len(rows)} completed runs")
    return pl.save_figure(fig, os.path.join(d, "final_errors.png"), suptitle=True)


def plot(d, res, cols):
    name = res.get("scenario", {}).get("name", "")
    out = [pl.load_sibling("plot_landing_simulation").draw_figure1(
        d, res, cols, "figure1", f"{name}: dispersed closed-loop landings (Rea & Bishop Fig. 1)")]
    path = os.path.join(d, "runs.csv")
    if os.path.exists(path):
        with open(path, newline="") as f:
            rows = [r for r in csv.DictReader(f) if r["status"] == "completed"]
        if rows:
            out.append(draw_final_errors(d, name, rows))
    return out
