"""Figure 1 set of Rea & Bishop (section XII) for a `landing_simulation` result.

Called by scripts/plot.py as plot(dir, result_json_dict, columns_dict) -> [PNG paths].
Panels: (a) geocentric altitude vs total range to the target, (b) planet-relative speed,
(c) ground track (geocentric latitude vs longitude), (d) flight-path angle, (e) thrust pitch,
(f) thrust azimuth, (g) total angle of attack, (h) time-to-go. The nominal flight is the solid
red line; in a divert run the nominal flight to the primary target is the dashed cyan line; each
dispersed run (landing_monte_carlo) is a thin blue line.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotlib as pl  # noqa: E402

PANELS = [
    ("range_m", "altitude_m", "total range to target [m]", "geocentric altitude [m]",
     "(a) altitude vs range"),
    ("t_s", "speed_mps", "t [s]", "planet-relative speed [m/s]", "(b) speed"),
    ("longitude_deg", "latitude_deg", "longitude [deg]", "geocentric latitude [deg]",
     "(c) ground track"),
    ("t_s", "flight_path_angle_deg", "t [s]", "flight-path angle [deg]", "(d) flight-path angle"),
    ("t_s", "thrust_pitch_deg", "t [s]", "thrust pitch [deg]", "(e) thrust pitch"),
    ("t_s", "thrust_azimuth_deg", "t [s]", "thrust azimuth [deg]", "(f) thrust azimuth"),
    ("t_s", "angle_of_attack_deg", "t [s]", "total angle of attack [deg]",
     "(g) total angle of attack"),
    ("t_s", "time_to_go_s", "t [s]", "time-to-go [s]", "(h) time-to-go"),
]


def figure1_lines(cols, panels=PANELS):
    """What each Figure 1 panel draws: [(panel, [(run id, x values, y values)])], one line per
    run (plotlib.split_runs), the thrust azimuth unwrapped through 0/360 deg."""
    runs = pl.split_runs(cols)
    out = []
    for panel in panels:
        x, y = panel[0], panel[1]
        if x not in cols or y not in cols:
            out.append((panel, []))
            continue
        lines = []
        for r, c in sorted(runs.items()):
            ys = pl.unwrap_deg(c[y]) if y == "thrust_azimuth_deg" else c[y]
            lines.append((r, c[x], ys))
        out.append((panel, lines))
    return out


def draw_figure1(d, res, cols, stem, title, panels=PANELS):
    drawn = figure1_lines(cols, panels)
    fig, axes = plt.subplots(4, 2, figsize=(11, 14))
    dispersed = False
    for ax, ((x, y, xl, yl, name), lines) in zip(axes.flat, drawn):
        if not lines:
            ax.set_visible(False)
            continue
        for r, xs, ys in lines:
            if r >= 0:
                dispersed = True
                ax.plot(xs, ys, color="tab:blue", lw=0.4, alpha=0.5)
        for r, xs, ys in lines:
            if r == -2:
                ax.plot(xs, ys, "c--", lw=1.2, label="nominal, primary target")
            elif r == -1:
                label = "nominal, divert target" if any(q[0] == -2 for q in lines) else "nominal"
                ax.plot(xs, ys, "r-", lw=1.2, label=label)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(name, fontsize=9)
        ax.grid(True, lw=0.3)
        pl.readable_ticks(ax)
    if dispersed:
        axes.flat[0].plot([], [], color="tab:blue", lw=0.6, label="dispersed runs")
    if len(axes.flat[0].get_legend_handles_labels()[0]) > 1:  # one nominal line needs no legend
        axes.flat[0].legend(fontsize=7)
    fig.suptitle(title)
    p = pl.save_figure(fig, os.path.join(d, stem + ".png"), suptitle=True)
    return p


def plot(d, res, cols):
    name = res.get("scenario", {}).get("name", "")
    return [draw_figure1(d, res, cols, "figure1", f"{name}: closed-loop landing (Rea & Bishop Fig. 1)")]
