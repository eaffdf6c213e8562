"""One powered-descent guidance solution (Rea & Bishop sections X-XI) in the flat topocentric
frame, drawn as the Figure 1 set: (a) altitude vs range, (b) speed, (c) ground track (north vs
east), (d) flight-path angle, (e) thrust pitch, (f) thrust azimuth, (g) total angle of attack,
(h) time-to-go. Called by scripts/plot.py as plot(dir, result_json_dict, columns_dict).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotlib as pl  # noqa: E402


def plot(d, res, cols):
    mod = pl.load_sibling("plot_landing_simulation")
    panels = list(mod.PANELS)
    panels[0] = ("range_m", "altitude_m", "range to target [m]", "altitude Z [m]",
                 "(a) altitude vs range")
    panels[2] = ("east_m", "north_m", "east [m]", "north [m]", "(c) ground track")
    name = res.get("scenario", {}).get("name", "")
    return [mod.draw_figure1(d, res, cols, "figure1",
                             f"{name}: guidance solution (flat frame)", panels)]
