#!/usr/bin/env python3
"""Renders a Targetkit result directory (result.json + trajectory.csv) to PNG figures.

Usage: plot.py DIR   (run by `targetkit plot DIR`; needs python3-matplotlib and python3-numpy)

Figures written to DIR:
  trajectory.png  projections of the trajectory (every kind with x/y/z columns);
                  kinds with Moon-centred columns get a Moon-centred and an Earth-centred view
  history.png     constraint-error and step norms per iteration (when there is a history)
  profile.png     kind-specific time histories (altitude, primer magnitude, speed, ...)
  sweep.png       a sweep's result columns against its first axis (plot_sweep.py)
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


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


def scale_of(values):
    m = max((abs(v) for v in values if not math.isnan(v)), default=0.0)
    return (1000.0, "km") if m > 1.0e5 else (1.0, "m")


def plot_views(ax_xy, ax_xz, cols, prefix, title, body_radius_m=None, segments=None, zoom_m=None):
    xs, ys, zs = cols[prefix + "x_m"], cols[prefix + "y_m"], cols[prefix + "z_m"]
    if zoom_m is not None:
        # Keep the samples near the centre body (e.g. the lunar departure in a Moon-centred view).
        keep = [i for i in range(len(xs)) if math.sqrt(xs[i]**2 + ys[i]**2 + zs[i]**2) < zoom_m]
        if len(keep) > 2:
            xs = [xs[i] for i in keep]
            ys = [ys[i] for i in keep]
            zs = [zs[i] for i in keep]
            if segments is not None:
                segments = [segments[i] for i in keep]
            title += f" (within {zoom_m / 1e3:.0f} km)"
    k, unit = scale_of(xs + ys + zs)
    X = [v / k for v in xs]
    Y = [v / k for v in ys]
    Z = [v / k for v in zs]
    if segments is not None:
        on = [i for i, s in enumerate(segments) if s > 0.5]
        ax_xy.plot(X, Y, lw=0.8, color="tab:blue", label="coast")
        ax_xz.plot(X, Z, lw=0.8, color="tab:blue")
        if on:
            ax_xy.plot([X[i] for i in on], [Y[i] for i in on], ".", ms=2, color="tab:red",
                       label="thrust")
            ax_xz.plot([X[i] for i in on], [Z[i] for i in on], ".", ms=2, color="tab:red")
    else:
        ax_xy.plot(X, Y, lw=0.8)
        ax_xz.plot(X, Z, lw=0.8)
    for ax, a, b in ((ax_xy, X, Y), (ax_xz, X, Z)):
        ax.plot(a[0], b[0], "go", ms=4, label="start")
        ax.plot(a[-1], b[-1], "rs", ms=4, label="end")
        if body_radius_m:
            ax.add_patch(plt.Circle((0, 0), body_radius_m / k, color="0.75", alpha=0.4, zorder=0))
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.3)
    ax_xy.set_xlabel(f"x [{unit}]")
    ax_xy.set_ylabel(f"y [{unit}]")
    ax_xz.set_xlabel(f"x [{unit}]")
    ax_xz.set_ylabel(f"z [{unit}]")
    ax_xy.set_title(title + " (x-y)")
    ax_xz.set_title(title + " (x-z)")
    ax_xy.legend(fontsize=7)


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
    block = res.get(kind, {})
    name = res.get("scenario", {}).get("name", "")
    written = []

    seg = cols.get("thrusting")
    central = block.get("central_body", "earth") if isinstance(block, dict) else "earth"
    radii = {"earth": 6378137.0, "moon": 1737400.0}
    views = []
    if all(c in cols for c in ("x_m", "y_m", "z_m")):
        views.append(("", f"{central}-centred" if kind != "periodic_orbit" else "rotating frame",
                      radii.get(central)))
    if all(c in cols for c in ("moon_x_m", "moon_y_m", "moon_z_m")):
        views.insert(0, ("moon_", "Moon-centred", radii["moon"]))
    if all(c in cols for c in ("earth_x_m", "earth_y_m", "earth_z_m")):
        views.append(("earth_", "Earth-centred", radii["earth"]))
    if views:
        fig, axes = plt.subplots(len(views), 2, figsize=(11, 5 * len(views)), squeeze=False)
        for row, (prefix, title, rad) in enumerate(views):
            zoom = 6.0e7 if (prefix == "moon_" and len(views) > 1) else None
            plot_views(axes[row][0], axes[row][1], cols, prefix, title, rad, seg, zoom)
        fig.suptitle(f"{name}: trajectory ({res.get('status')})")
        fig.tight_layout()
        p = os.path.join(d, "trajectory.png")
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)

    hist = res.get("history", [])
    if hist:
        it = [h["iteration"] for h in hist]
        fig, ax = plt.subplots(figsize=(7, 4))
        # Zero or missing values (iteration 0 has no step) have no place on a log axis.
        def positive(key):
            pts = [(i, h.get(key)) for i, h in zip(it, hist)]
            return [p for p in pts if p[1] is not None and p[1] > 0.0]
        c = positive("constraint_norm")
        s = positive("step_norm")
        if c:
            ax.semilogy([p[0] for p in c], [p[1] for p in c], "o-", label="constraint-error norm")
        if s:
            ax.semilogy([p[0] for p in s], [p[1] for p in s], "s--", label="step norm")
        ax.set_xlabel("iteration")
        ax.grid(True, which="both", lw=0.3)
        ax.legend()
        ax.set_title(f"{name}: convergence")
        fig.tight_layout()
        p = os.path.join(d, "history.png")
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)

    # Time histories: every column that is a known profile quantity, against time.
    t_col = "t_s" if "t_s" in cols else None
    profile_names = [c for c in ("altitude_km", "r_m", "speed_mps", "primer_magnitude",
                                 "switching_function", "mass_kg", "flight_path_angle_deg",
                                 "thrust_pitch_deg", "thrust_azimuth_deg",
                                 "angle_of_attack_deg", "time_to_go_s", "thrust_accel_mps2",
                                 "jacobi")
                     if c in cols]
    if t_col and profile_names:
        n = len(profile_names)
        fig, axes = plt.subplots(n, 1, figsize=(8, 2.3 * n), sharex=True, squeeze=False)
        for ax, c in zip(axes[:, 0], profile_names):
            ax.plot(cols[t_col], cols[c], lw=0.9)
            ax.set_ylabel(c, fontsize=8)
            ax.grid(True, lw=0.3)
        axes[-1][0].set_xlabel("t [s]")
        fig.suptitle(f"{name}: time histories")
        fig.tight_layout()
        p = os.path.join(d, "profile.png")
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)

    extra = os.path.join(os.path.dirname(os.path.abspath(__file__)), f"plot_{kind}.py")
    if os.path.exists(extra):
        import importlib.util
        spec = importlib.util.spec_from_file_location(f"plot_{kind}", extra)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        written += mod.plot(d, res, cols)

    for p in written:
        print(f"wrote {p}")
    if not written:
        print("nothing to plot", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
