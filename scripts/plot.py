#!/usr/bin/env python3
"""Renders a Targetkit result directory (result.json + trajectory.csv) to PNG figures.

Usage: plot.py DIR   (run by `targetkit plot DIR`; needs python3-matplotlib and python3-numpy)

Figures written to DIR (docs/results.md, "Figures"):
  trajectory.png  projections of the trajectory in each frame trajectory.csv has (x-z left out
                  for a planar one), maneuvers and the entry interface marked; CR3BP results
                  in the rotating frame with the Earth, the Moon and L1..L5 (from mu)
  history.png     constraint-error and step norms per iteration on a log axis, one series per
                  solver stage, non-positive values left out; one entry as text
  profile.png     kind-specific time histories (altitude, primer magnitude, speed, ...), one
                  line per Monte Carlo run, azimuth unwrapped
  plot_<kind>.py  the kind's own figures (figure1.png, burn_<name>.png, sweep.png, ...)
The numbers each figure draws come from functions that do not draw (trajectory_views,
profile_panels, plotlib.history_series), tested in tests/plots.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotlib as pl  # noqa: E402


def load_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    head = rows[0]
    cols = {h: [] for h in head}
    for r in rows[1:]:
        for h, v in zip(head, r):
            cols[h].append(float(v) if v != "" else math.nan)
    return cols


BODY_RADIUS_M = {"earth": 6378137.0, "moon": 1737400.0}
MAX_NAMED_MANEUVERS = 8  # more maneuvers than this are not marked one by one on trajectory.png


def scale_of(values):
    m = max((abs(v) for v in values if not math.isnan(v)), default=0.0)
    return (1000.0, "km") if m > 1.0e5 else (1.0, "m")


def cr3bp_system(block):
    """(mu, L* [m]) of a CR3BP result's block (`system` with `mu` and `length_m` or
    `length_km`), or None when the block carries no such system."""
    sysb = block.get("system") if isinstance(block, dict) else None
    if not isinstance(sysb, dict) or not pl.finite(sysb.get("mu")):
        return None
    if pl.finite(sysb.get("length_m")):
        return sysb["mu"], sysb["length_m"]
    if pl.finite(sysb.get("length_km")):
        return sysb["mu"], sysb["length_km"] * 1e3
    return None


def is_rotating_frame(kind, block):
    """True for the CR3BP results, whose x_m... columns are in the barycentric rotating frame."""
    if kind == "periodic_orbit" or cr3bp_system(block) is not None:
        return True
    model = str(block.get("model", "")) if isinstance(block, dict) else ""
    return model.lower().startswith("cr3bp")


def sample_at(ts, values, t):
    """values linearly interpolated at time t (ts increasing), None outside [ts[0], ts[-1]]."""
    if not ts or t < ts[0] or t > ts[-1]:
        return None
    for i in range(1, len(ts)):
        if ts[i] >= t:
            if ts[i] == ts[i - 1]:
                return values[i]
            f = (t - ts[i - 1]) / (ts[i] - ts[i - 1])
            return values[i - 1] + f * (values[i] - values[i - 1])
    return values[-1]


def trajectory_views(res, cols):
    """What trajectory.png draws: one view per frame the trajectory has columns for.

    Each view: title, unit, X, Y, Z (scaled), planar (z negligible: the x-z panel is left out),
    thrust (sample indices on thrust arcs or None), bodies [(name, x, y, radius)] and marks
    [(label, x, y, z)] in the view's unit, end_label (what the last sample is)."""
    kind = res.get("problem", "")
    block = res.get(kind, {})
    block = block if isinstance(block, dict) else {}
    rotating = is_rotating_frame(kind, block)
    central = block.get("central_body", "earth")
    frames = []
    if all(c in cols for c in ("x_m", "y_m", "z_m")):
        if rotating:
            frames.append(("", "rotating frame, barycentric", None))
        else:
            frames.append(("", f"{str(central).capitalize()}-centred", central))
    if all(c in cols for c in ("moon_x_m", "moon_y_m", "moon_z_m")):
        frames.insert(0, ("moon_", "Moon-centred", "moon"))
    if all(c in cols for c in ("earth_x_m", "earth_y_m", "earth_z_m")):
        frames.append(("earth_", "Earth-centred", "earth"))
    tei = "moon_x_m" in cols and "epoch_tdb_s" in cols
    t = cols.get("t_s", [])
    seg = cols.get("thrusting")
    views = []
    for prefix, title, body in frames:
        xs, ys, zs = cols[prefix + "x_m"], cols[prefix + "y_m"], cols[prefix + "z_m"]
        idx = list(range(len(xs)))
        if prefix == "moon_" and len(frames) > 1:
            # Keep the samples near the Moon (the lunar departure in a Moon-centred view).
            zoom_m = 6.0e7
            keep = [i for i in idx if math.sqrt(xs[i]**2 + ys[i]**2 + zs[i]**2) < zoom_m]
            if len(keep) > 2:
                idx = keep
                title += f" (within {zoom_m / 1e3:.0f} km)"
        k, unit = scale_of([xs[i] for i in idx] + [ys[i] for i in idx] + [zs[i] for i in idx])
        X = [xs[i] / k for i in idx]
        Y = [ys[i] / k for i in idx]
        Z = [zs[i] / k for i in idx]
        v = {"title": title, "unit": unit, "X": X, "Y": Y, "Z": Z, "bodies": [], "marks": [],
             "thrust": None, "end_label": "end"}
        if seg is not None:
            v["thrust"] = [j for j, i in enumerate(idx) if seg[i] > 0.5]
        if body in BODY_RADIUS_M:
            v["bodies"].append((body.capitalize(), 0.0, 0.0, BODY_RADIUS_M[body] / k))
        elif rotating and cr3bp_system(block):
            mu, length = cr3bp_system(block)
            lp = pl.libration_points(mu)
            pts = [(n, x * length / k, y * length / k) for n, (x, y) in lp.items()]
            earth = ("Earth", -mu * length / k, 0.0, BODY_RADIUS_M["earth"] / k)
            moon = ("Moon", (1.0 - mu) * length / k, 0.0, BODY_RADIUS_M["moon"] / k)
            # The view spans the trajectory, the Moon, L1 and L2; whatever else lies inside is
            # drawn too (the Earth for a DRO mission; L3-L5 seldom).
            near = [(n, x, y) for n, x, y in pts if n in ("L1", "L2")] + [moon[:3]]
            lo_x = min(X + [p[1] for p in near])
            hi_x = max(X + [p[1] for p in near])
            lo_y = min(Y + [p[2] for p in near])
            hi_y = max(Y + [p[2] for p in near])
            pad = 0.1 * max(hi_x - lo_x, hi_y - lo_y)

            def inside(x, y):
                return lo_x - pad <= x <= hi_x + pad and lo_y - pad <= y <= hi_y + pad

            v["bodies"] = [b for b in (earth, moon) if inside(b[1], b[2])]
            v["libration_points"] = [p for p in pts if inside(p[1], p[2])]
        elif rotating:
            v["note"] = "primaries and L points not drawn:\nresult.json gives no system (mu, L*)"
        if tei:
            v["end_label"] = "entry interface"
        # Maneuvers at their start (impulses have no thrust arc to show them); a low-thrust
        # plan of many thrust arcs is left to its red arcs.
        mans = res.get("maneuvers", [])
        for m in mans if len(mans) <= MAX_NAMED_MANEUVERS else []:
            ts = [t[i] for i in idx]
            if not isinstance(m, dict) or not pl.finite(m.get("start_s")) or not ts:
                continue
            px = sample_at(ts, X, m["start_s"])
            if px is None:
                continue
            v["marks"].append((str(m.get("name", "")), px, sample_at(ts, Y, m["start_s"]),
                               sample_at(ts, Z, m["start_s"])))
        v["planar"] = pl.is_planar(Z, X, Y)
        span = max(max(X) - min(X), max(Y) - min(Y), max(Z) - min(Z), 1e-300)
        gap = math.sqrt((X[-1] - X[0])**2 + (Y[-1] - Y[0])**2 + (Z[-1] - Z[0])**2)
        v["closed"] = gap < 1e-6 * span  # one period of a periodic orbit
        views.append(v)
    return views


def draw_view(ax_xy, ax_xz, v):
    """One view of trajectory_views() on an x-y and (when not planar) an x-z axis."""
    X, Y, Z = v["X"], v["Y"], v["Z"]
    panels = [(ax_xy, Y, "y", 2)] + ([(ax_xz, Z, "z", 3)] if ax_xz is not None else [])
    for ax, B, bname, bi in panels:
        ax.plot(X, B, lw=0.8, color="tab:blue", label="trajectory" if not v["thrust"] else "coast")
        if v["thrust"]:
            on = v["thrust"]
            ax.plot([X[i] for i in on], [B[i] for i in on], ".", ms=2, color="tab:red",
                    label="thrust")
        if v.get("closed"):
            ax.plot(X[0], B[0], "go", ms=4, label="start = end (one period)")
        else:
            ax.plot(X[0], B[0], "go", ms=4, label="start")
            ax.plot(X[-1], B[-1], "rs", ms=4, label=v["end_label"])
        for k, (name, mx, my, mz) in enumerate(v["marks"]):
            mb = my if bname == "y" else mz
            ax.plot(mx, mb, "x", color="tab:red", ms=7, mew=1.5,
                    label="maneuver start" if k == 0 else None)
            off = ((5, 5), (5, -11), (-28, 5))[k % 3]  # neighbouring names apart
            ax.annotate(name, (mx, mb), textcoords="offset points", xytext=off, fontsize=7,
                        color="tab:red")
        for name, bx, by, br in v["bodies"]:
            by_ = by if bname == "y" else 0.0
            ax.add_patch(plt.Circle((bx, by_), br, color="0.6", alpha=0.6, zorder=0))
            ax.plot(bx, by_, "+", color="0.3", ms=5)
            ax.annotate(name, (bx, by_), textcoords="offset points", xytext=(4, -11), fontsize=8,
                        color="0.3")
        for name, lx, ly in v.get("libration_points", []):
            ly_ = ly if bname == "y" else 0.0
            ax.plot(lx, ly_, "d", color="tab:purple", ms=4)
            ax.annotate(name, (lx, ly_), textcoords="offset points", xytext=(4, 4), fontsize=8,
                        color="tab:purple")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.3)
        ax.set_xlabel(f"x [{v['unit']}]")
        ax.set_ylabel(f"{bname} [{v['unit']}]")
        pl.readable_ticks(ax)
    if v.get("note"):
        ax_xy.text(0.02, 0.02, v["note"], transform=ax_xy.transAxes, fontsize=7, color="0.4")
    ax_xy.set_title(v["title"] + (" (x-y; planar, z = 0)" if v["planar"] else " (x-y)"),
                    fontsize=10)
    if ax_xz is not None:
        ax_xz.set_title(v["title"] + " (x-z)", fontsize=10)
    ax_xy.legend(fontsize=7)


def draw_trajectory(d, name, status, views):
    ncols = 1 if all(v["planar"] for v in views) else 2
    fig, axes = plt.subplots(len(views), ncols, figsize=(6.5 * ncols, 5.5 * len(views)),
                             squeeze=False)
    for row, v in enumerate(views):
        ax_xz = axes[row][1] if ncols == 2 and not v["planar"] else None
        if ncols == 2 and v["planar"]:
            axes[row][1].set_visible(False)
        draw_view(axes[row][0], ax_xz, v)
    fig.suptitle(f"{name}: trajectory ({status})")
    p = pl.save_figure(fig, os.path.join(d, "trajectory.png"), suptitle=True)
    return p


def draw_history(d, name, hist, objective_label=None):
    """history.png from plotlib.history_series: one line per stage and quantity on a log axis,
    stages side by side and named; a single entry as text. With objective_label (an optimizer's
    history, every entry with an `objective`), a second panel shows the objective."""
    data = pl.history_series(hist)
    objective = [h.get("objective") for h in hist]
    with_objective = (objective_label is not None and data["text"] is None and
                      len(objective) > 1 and all(pl.finite(v) for v in objective))
    if with_objective:
        fig, (ax, ax_obj) = plt.subplots(2, 1, figsize=(8, 8), sharex=True,
                                         gridspec_kw={"height_ratios": [3, 2]})
        ax_obj.plot(range(len(objective)), objective, ".-", color="tab:green", ms=3, lw=1.0)
        ax_obj.set_ylabel(objective_label)
        # Values, not an offset: "+2.6064e3" above the axis hides what the objective is.
        ax_obj.ticklabel_format(axis="y", useOffset=False, style="plain")
        ax_obj.grid(True, lw=0.3)
        ax_obj.set_title(f"objective: {objective[0]:.6g} -> {objective[-1]:.6g}", fontsize=9)
    else:
        fig, ax = plt.subplots(figsize=(8, 6 if data["boundaries"] else 4.5))
    if data["text"] is not None:
        ax.axis("off")
        ax.text(0.5, 0.5, data["text"], ha="center", va="center", fontsize=11,
                transform=ax.transAxes)
    else:
        colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        nstages = max((s["stage"] for s in data["series"]), default=0) + 1
        for s in data["series"]:
            col = "tab:blue" if nstages == 1 and s["key"] == "constraint_norm" else (
                "tab:orange" if nstages == 1 else colors[s["stage"] % len(colors)])
            style = "o-" if s["key"] == "constraint_norm" else "s--"
            few = nstages <= 6
            ax.semilogy(s["x"], s["y"], style, color=col, ms=3 if not few else 4, lw=1.0,
                        label=s["label"] if few else None)
        if nstages > 6:  # the legend names the quantities; the stages are written on the axis
            ax.plot([], [], "o-", color="0.3", label="constraint-error norm")
            ax.plot([], [], "s--", color="0.3", label="step norm")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        if data["boundaries"]:
            ax.set_xlim(-0.5, data["boundaries"][-1][1] + 0.5)  # stages without points too
            for x0, _, _ in data["boundaries"][1:]:
                ax.axvline(x0 - 0.5, color="0.6", lw=0.6, ls=":")
            # Stage names on a top axis, at the middle of each stage.
            top = ax.secondary_xaxis("top")
            top.set_xticks([0.5 * (a + b) for a, b, _ in data["boundaries"]])
            top.set_xticklabels([lab for _, _, lab in data["boundaries"]], rotation=90,
                                fontsize=6 if len(data["boundaries"]) > 6 else 8)
            top.tick_params(length=2)
        (ax_obj if with_objective else ax).set_xlabel(
            "entry of the history (all stages, in solver order)"
            if data["boundaries"] or with_objective else "iteration")
        ax.grid(True, which="both", lw=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="lower left")
    ax.set_title(f"{name}: convergence")
    p = pl.save_figure(fig, os.path.join(d, "history.png"))
    return p


PROFILE_COLUMNS = (
    ("altitude_km", "altitude [km]"), ("r_m", None), ("speed_mps", "speed [m/s]"),
    ("primer_magnitude", "primer magnitude |p|"), ("switching_function", "switching function"),
    ("mass_kg", "mass [kg]"), ("flight_path_angle_deg", "flight-path angle [deg]"),
    ("thrust_pitch_deg", "thrust pitch [deg]"), ("thrust_azimuth_deg", "thrust azimuth [deg]"),
    ("angle_of_attack_deg", "angle of attack [deg]"), ("time_to_go_s", "time-to-go [s]"),
    ("thrust_accel_mps2", "thrust acceleration [m/s²]"), ("jacobi", None))


def time_axis(ts):
    """(divisor, label) for a time axis: seconds, minutes, hours or days by the span."""
    span = max((abs(v) for v in ts if pl.finite(v)), default=0.0)
    if span > 3 * 86400.0:
        return 86400.0, "t [days]"
    if span > 3 * 3600.0:
        return 3600.0, "t [h]"
    if span > 600.0:
        return 60.0, "t [min]"
    return 1.0, "t [s]"


def profile_panels(res, cols):
    """What profile.png draws: [{"column", "label", "lines": [{"run", "t", "y"}]}], one panel
    per known column, one line per run (landing_monte_carlo: run -1 the nominal flight, -2 the
    nominal flight to the primary target, 0... the dispersed runs), time in the unit of
    time_axis(). An azimuth is unwrapped through 0/360 deg; propagate's r_m becomes the
    altitude above the central body in km (the distance from the barycentre for the CR3BP);
    the Jacobi constant is drawn as its change from the first sample."""
    if "t_s" not in cols:
        return [], "t [s]"
    kind = res.get("problem", "")
    block = res.get(kind, {})
    block = block if isinstance(block, dict) else {}
    div, tlabel = time_axis(cols["t_s"])
    runs = pl.split_runs(cols)
    panels = []
    for c, label in PROFILE_COLUMNS:
        if c not in cols or (c == "r_m" and "altitude_km" in cols):
            continue
        lines = []
        for r, rc in sorted(runs.items()):
            y = rc[c]
            if c == "thrust_azimuth_deg":
                y = pl.unwrap_deg(y)
            lines.append({"run": r, "t": [v / div for v in rc["t_s"]], "y": y})
        if c == "r_m":
            if is_rotating_frame(kind, block):
                label = "distance from the barycentre [km]"
                for ln in lines:
                    ln["y"] = [v / 1e3 for v in ln["y"]]
            else:
                body = block.get("central_body", "earth")
                radius = BODY_RADIUS_M.get(body, 0.0)
                label = f"altitude above the {body.capitalize()} [km]"
                for ln in lines:
                    ln["y"] = [(v - radius) / 1e3 for v in ln["y"]]
        if c == "jacobi":
            c0 = next((v for v in cols["jacobi"] if pl.finite(v)), 0.0)
            label = f"Jacobi C − C(0)\nC(0) = {c0:.10f}"
            for ln in lines:
                ln["y"] = [v - c0 for v in ln["y"]]
        panels.append({"column": c, "label": label, "lines": lines})
    return panels, tlabel


def draw_profile(d, name, panels, tlabel):
    n = len(panels)
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.2 + 2.2 * n), sharex=True, squeeze=False)
    for ax, pnl in zip(axes[:, 0], panels):
        dispersed = [ln for ln in pnl["lines"] if ln["run"] >= 0]
        for k, ln in enumerate(dispersed):
            ax.plot(ln["t"], ln["y"], color="tab:blue", lw=0.4, alpha=0.5,
                    label=f"dispersed runs ({len(dispersed)})" if k == 0 else None)
        for ln in pnl["lines"]:
            if ln["run"] == -2:
                ax.plot(ln["t"], ln["y"], "c--", lw=1.2, label="nominal, primary target")
            elif ln["run"] == -1:
                ax.plot(ln["t"], ln["y"], color="tab:red" if dispersed else "tab:blue", lw=1.0,
                        label="nominal" if dispersed else None)
        ax.set_ylabel(pnl["label"], fontsize=8)
        ax.grid(True, lw=0.3)
        ax.yaxis.get_major_formatter().set_useOffset(False)
    if any(ln["run"] >= 0 for ln in panels[0]["lines"]):
        axes[0][0].legend(fontsize=7)
    axes[-1][0].set_xlabel(tlabel)
    fig.suptitle(f"{name}: time histories")
    p = pl.save_figure(fig, os.path.join(d, "profile.png"), suptitle=True)
    return p


class BadResult(Exception):
    """A result directory that is not what `targetkit run` writes (exit status 2)."""


def read_result(d):
    """Reads and checks DIR/result.json and DIR/trajectory.csv (formats in docs/results.md)."""
    path = os.path.join(d, "result.json")
    try:
        with open(path, encoding="utf-8") as f:
            res = json.load(f)
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise BadResult(f"{path}: not a readable result.json: {e}") from None
    if not isinstance(res, dict):
        raise BadResult(f"{path}: expected a JSON object at the top level")
    for key, kind in (("problem", str), ("status", str), ("scenario", dict), ("history", list)):
        if not isinstance(res.get(key), kind):
            raise BadResult(f"{path}: '{key}' is missing or not a JSON {kind.__name__}")
    for i, h in enumerate(res["history"]):
        if not isinstance(h, dict) or not isinstance(h.get("iteration"), int):
            raise BadResult(f"{path}: history[{i}] has no integer 'iteration'")
    csv_path = os.path.join(d, "trajectory.csv")
    if not os.path.exists(csv_path) and res.get("problem") == "sweep":
        return res, {}  # a sweep has no trajectory of its own
    try:
        cols = load_csv(csv_path)
    except (OSError, UnicodeDecodeError, ValueError, csv.Error) as e:
        raise BadResult(f"{csv_path}: not a readable trajectory.csv: {e}") from None
    return res, cols


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    try:
        res, cols = read_result(d)
    except BadResult as e:
        print(f"plot: {e}", file=sys.stderr)
        return 2
    kind = res.get("problem", "")
    name = res.get("scenario", {}).get("name", "")
    written = []

    views = trajectory_views(res, cols)
    if views:
        written.append(draw_trajectory(d, name, res.get("status"), views))
    if res.get("history"):
        opt = (res.get(kind) or {}).get("optimization") if isinstance(res.get(kind), dict) else None
        objective = {"delta_v_sum_mps": "ΔV sum [m/s]", "propellant_kg": "propellant [kg]"}.get(
            (opt or {}).get("objective"))
        written.append(draw_history(d, name, res["history"], objective))
    panels, tlabel = profile_panels(res, cols)
    if panels:
        written.append(draw_profile(d, name, panels, tlabel))

    if os.path.exists(os.path.join(pl.HERE, f"plot_{kind}.py")):
        written += pl.load_sibling(f"plot_{kind}").plot(d, res, cols)

    for p in written:
        print(f"wrote {p}")
    if not written:
        print("nothing to plot", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
