"""Figures of a two_level_targeter result beyond the generic ones.

Trans-Earth injection: close-ups of each finite burn (Scarritt, Marchand & Weeks Figs 4-6 and
8-10), the Moon-centred trajectory around each burn with thrusting samples in red; writes
burn_<name>.png per burn, nothing for an impulsive plan.

L1-to-L2 low-thrust transfer (York & Howell): transfer.png, the minimum-norm and the LLE-weighted
answers in the rotating frame with thrust arcs in red, the thrust direction at the start of each
thrust arc as an arrow (length by throttle), the two Lyapunov orbits, the Moon and L1/L2
(their Fig 9); lle_weights.png, the normalized local-Lyapunov-exponent weight of every patch
point (their Fig 8); history.png, the constraint norm per iteration of both re-targetings.

EM-1-like DRO mission (York & Howell, case dro_mission): mission.png, the finite-burn answer in
the rotating frame with the burns in red and their names, the impulsive reference dashed, the
DRO, the Earth and the Moon, and a close-up of the Moon (their Fig 10); with a continuation,
family.png, the family's trajectories coloured by T_max, family_milestone.png, the member at the
milestone thrust with its thrust arcs (the paper's Fig 11 at 75 N), and family_propellant.png, the
propellant against T_max (log axis) with the Isp steps marked.

Optimized impulsive plans (block `optimization.primer`): primer.png, Lawden's primer-vector
magnitude against time with the impulses marked, the |p| = 1 line and the largest value between
impulses; the coasts before the first and after the last impulse dashed (extrapolated costate)."""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotlib as pl  # noqa: E402


def moon_in_view(x, y, radius_km):
    """True when a Moon of radius_km at the origin lies within (or next to) the extent of the
    samples x, y [km], so that drawing it does not shrink a close-up to a dot."""
    span = max(max(x) - min(x), max(y) - min(y))
    return (min(x) - span - radius_km <= 0.0 <= max(x) + span + radius_km and
            min(y) - span - radius_km <= 0.0 <= max(y) + span + radius_km)


def runs_of(flags):
    """Index runs where flags[i] is set."""
    runs, cur = [], []
    for i, f in enumerate(flags):
        if f:
            if cur and i != cur[-1] + 1:
                runs.append(cur)
                cur = []
            cur.append(i)
    if cur:
        runs.append(cur)
    return runs


def milestone_member(members, milestone_n):
    """The family member nearest the milestone thrust (in ln T_max) at the last member's Isp."""
    same_isp = [m for m in members if m["isp_s"] == members[-1]["isp_s"]]
    return min(same_isp, key=lambda m: abs(math.log(m["thrust_N"] / milestone_n)))


def draw_l1_l2(ax, mu, l_km):
    """L1 and L2 of the system (plotlib.libration_points) as purple diamonds, x in km."""
    if not mu:
        return
    lp = pl.libration_points(mu)
    for k, n in enumerate(("L1", "L2")):
        x = lp[n][0] * l_km
        ax.plot([x], [0.0], "d", color="tab:purple", ms=5,
                label="L1, L2" if k == 0 else None)
        ax.annotate(n, (x, 0.0), textcoords="offset points", xytext=(4, 5), fontsize=8,
                    color="tab:purple")


def plot_low_thrust(d, res, block):
    name = res.get("scenario", {}).get("name", "")
    stages = {s["name"]: s for s in block.get("stages", [])}
    shown = [s for s in ("rotating-minimum-norm", "rotating-lle") if s in stages]
    if not shown:
        return []
    written = []
    sysb = block.get("system", {})
    l_km, mu = sysb.get("length_km", 1.0), sysb.get("mu", 0.0)
    fig, axes = plt.subplots(1, len(shown), figsize=(7 * len(shown), 6), squeeze=False)
    for ax, key in zip(axes[0], shown):
        st = stages[key]
        for orb, col in (("l1", "tab:green"), ("l2", "tab:purple")):
            path = block.get("orbits", {}).get(orb, {}).get("path")
            if path:
                ax.plot(path["x_km"], path["y_km"], lw=1.0, color=col, label=f"{orb.upper()} Lyapunov")
        p = st["path"]
        x, y, on = p["x_km"], p["y_km"], p["thrusting"]
        ax.plot(x, y, lw=0.8, color="tab:blue", label="coast")
        for k, r in enumerate(runs_of([f > 0 for f in on])):
            lo = max(r[0] - 1, 0)
            ax.plot(x[lo:r[-1] + 1], y[lo:r[-1] + 1], lw=1.6, color="tab:red",
                    label="thrust" if k == 0 else None)
        pp = st.get("patch_points_km", [])
        ax.plot([q[0] for q in pp], [q[1] for q in pp], ".", ms=3, color="k", label="patch points")
        arrows = st.get("thrust_arrows", [])
        if arrows:
            span = max(max(x) - min(x), max(y) - min(y))
            sc = 0.06 * span
            ax.quiver([a[0] for a in arrows], [a[1] for a in arrows],
                      [a[2] * a[4] * sc for a in arrows], [a[3] * a[4] * sc for a in arrows],
                      angles="xy", scale_units="xy", scale=1, color="tab:red", width=0.003)
        ax.plot([(1 - mu) * l_km], [0.0], "o", color="0.4", ms=6, label="Moon")
        draw_l1_l2(ax, mu, l_km)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [km] (rotating)")
        ax.set_ylabel("y [km]")
        ax.grid(True, lw=0.3)
        ax.set_title(f"{key}: {st['iterations']} iterations, {st['propellant_kg']:.3f} kg "
                     f"({st['status']})", fontsize=10)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"{name}: transfer, thrust direction arc-constant in the rotating frame "
                 "(arrows: direction at each thrust arc's start, length by throttle)", fontsize=10)
    out = pl.save_figure(fig, os.path.join(d, "transfer.png"), suptitle=True)
    written.append(out)
    lle = stages.get("rotating-lle", {}).get("lle_weights", [])
    if lle:
        fig, ax = plt.subplots(figsize=(8, 3.5))
        ax.bar(range(len(lle)), lle, color="tab:blue")
        ax.set_xlabel("patch point")
        ax.set_ylabel("Λ_i / Λ_min")
        ax.set_title(f"{name}: normalized local-Lyapunov-exponent weights (LLE answer)")
        ax.grid(True, axis="y", lw=0.3)
        out = pl.save_figure(fig, os.path.join(d, "lle_weights.png"))
        written.append(out)
    return written


def plot_primer(d, primer, status="converged"):
    s = primer["samples"]
    t = [v / 3600.0 for v in s["t_s"]]
    n = s["norm"]
    ex = s["extrapolated"]
    fig, (ax, az) = plt.subplots(1, 2, figsize=(12, 4.5), gridspec_kw={"width_ratios": [2, 1]})
    for a in (ax, az):
        for flag, style, label in ((0, "-", "between impulses"), (1, "--", "extrapolated")):
            for k, r in enumerate(runs_of([e == flag for e in ex])):
                a.plot([t[i] for i in r], [n[i] for i in r], style, lw=1.0, color="tab:blue",
                       label=label if k == 0 else None)
        a.axhline(1.0, color="0.4", lw=0.6)
        for im in primer["impulses"]:
            a.axvline(im["t_s"] / 3600.0, color="tab:red", lw=0.6, ls=":")
        a.grid(True, lw=0.3)
        a.set_xlabel("time after epoch [h]")
    ax.set_ylabel("primer magnitude |p|")
    for im in primer["impulses"]:
        ax.annotate(im["name"], (im["t_s"] / 3600.0, 1.0), textcoords="offset points",
                    xytext=(3, -12), fontsize=7, color="tab:red")
    if "max_at_s" in primer:
        tm = primer["max_at_s"] / 3600.0
        ax.plot([tm], [primer["max_norm_between_impulses"]], "o", ms=4, color="tab:orange",
                label=f"max between impulses {primer['max_norm_between_impulses']:.5f}")
    ax.legend(fontsize=7, loc="lower right")
    imps = [im["t_s"] / 3600.0 for im in primer["impulses"]]
    lo, hi = min(imps), max(imps)
    pad = 0.1 * (hi - lo)
    az.set_xlim(lo - pad, hi + pad)
    inside = [n[i] for i in range(len(t)) if lo - pad <= t[i] <= hi + pad]
    if inside:
        az.set_ylim(min(inside) - 0.02, max(max(inside), 1.0) + 0.02)
    az.set_title("impulses close up", fontsize=9)
    fig.suptitle("Lawden primer vector of the optimized impulsive plan" if status == "converged"
                 else f"Lawden primer vector of the optimizer's last iterate ({status}: not an optimum)")
    p = pl.save_figure(fig, os.path.join(d, "primer.png"), suptitle=True)
    return [p]


def plot_dro(d, res, block):
    name = res.get("scenario", {}).get("name", "")
    sysb = block.get("system", {})
    l_km, mu = sysb.get("length_km", 1.0), sysb.get("mu", 0.0)
    moon_x, earth_x = (1 - mu) * l_km, -mu * l_km
    fin = block.get("finite", {})
    imp = block.get("impulsive", {})
    # An optimized mission (the `optimization:` block): the optimum is the mission drawn, the
    # targeter's feasible answer beside it.
    opt = block.get("optimization") or {}
    opt_path = opt.get("path") if opt.get("path", {}).get("x_km") else None
    written = []

    def draw_path_with_burns(ax, p, coast_label, burn_label, lw, burn_lw):
        x, y = p["x_km"], p["y_km"]
        on = p.get("thrusting", [0] * len(x))
        ax.plot(x, y, lw=lw, color="tab:blue", label=coast_label)
        for k, r in enumerate(runs_of([f > 0 for f in on])):
            lo = max(r[0] - 1, 0)
            ax.plot(x[lo:r[-1] + 1], y[lo:r[-1] + 1], lw=burn_lw, color="tab:red",
                    label=burn_label if k == 0 else None)

    def draw_bodies(ax, zoom):
        ax.add_patch(plt.Circle((moon_x, 0), 1737.4, color="0.6", zorder=3))
        if not zoom:
            ax.add_patch(plt.Circle((earth_x, 0), 6378.1, color="tab:blue", alpha=0.5, zorder=3))
            ax.annotate("Earth", (earth_x, 0), textcoords="offset points", xytext=(6, 6))
        ax.annotate("Moon", (moon_x, 0), textcoords="offset points", xytext=(6, -12))
        draw_l1_l2(ax, mu, l_km)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.3)

    def draw(ax, zoom):
        dro = block.get("dro", {}).get("path")
        if dro:
            ax.plot(dro["x_km"], dro["y_km"], lw=0.8, color="tab:green", label="DRO")
        ip = imp.get("path")
        if ip:
            ax.plot(ip["x_km"], ip["y_km"], lw=0.8, ls="--", color="0.5", label="impulsive reference")
        p = fin.get("path")
        if p and opt_path:
            ax.plot(p["x_km"], p["y_km"], lw=0.8, ls=":", color="tab:orange",
                    label="targeter's feasible mission")
            draw_path_with_burns(ax, opt_path, "optimized mission (coast)", "burn", 1.0, 3.0)
        elif p:
            draw_path_with_burns(ax, p, "finite-burn mission (coast)", "burn", 1.0, 3.0)
        draw_bodies(ax, zoom)
        ax.set_xlabel("x [km], rotating frame, barycentric")
        ax.set_ylabel("y [km]")

    fig, axes = plt.subplots(1, 2, figsize=(14, 6))
    draw(axes[0], False)
    if opt_path:
        its = opt.get("iterations")
        axes[0].set_title(f"{name}: optimized mission\npropellant {opt.get('feasible', 0):.1f} -> "
                          f"{opt.get('optimal', 0):.1f} kg ({'?' if its is None else its} Ipopt "
                          f"iterations, {opt.get('status', '?')})", fontsize=10)
    else:
        its = fin.get("iterations")
        axes[0].set_title(f"{name}: finite-burn mission "
                          f"({'?' if its is None else its} iteration{'' if its == 1 else 's'})")
    axes[0].legend(loc="lower left", fontsize=8)
    draw(axes[1], True)
    # Close-up of the Moon: the DRO's extent.
    dro = block.get("dro", {})
    half = max(1.2 * dro.get("x_from_moon_km", 70000.0), 20000.0)
    axes[1].set_xlim(moon_x - 1.6 * half, moon_x + 1.6 * half)
    axes[1].set_ylim(-1.6 * half, 1.6 * half)
    # Burn labels at their start (the trajectory samples where thrusting begins).
    p = opt_path or fin.get("path")
    if p:
        starts = [r[0] for r in runs_of([f > 0 for f in p["thrusting"]])]
        burns = fin.get("burns", [])
        if opt_path:
            burns = [{"name": m["name"], "delta_v_mps": m["optimal_delta_v_mps"]}
                     for m in opt.get("maneuvers", [])]
        near = 0  # burns at the Moon (the flybys): labels to the left, stacked, with arrows
        for n, (i, b) in enumerate(zip(starts, burns)):
            x, y = p["x_km"][i], p["y_km"][i]
            at_moon = math.hypot(x - moon_x, y) < 10000.0
            for ax in axes:
                if at_moon:
                    ax.annotate(f"{b['name']} {b['delta_v_mps']:.0f} m/s", (x, y),
                                textcoords="offset points", xytext=(-95, 52 - 24 * near),
                                fontsize=8, color="tab:red",
                                arrowprops={"arrowstyle": "-", "color": "tab:red", "lw": 0.5})
                else:
                    ax.annotate(f"{b['name']} {b['delta_v_mps']:.0f} m/s", (x, y),
                                textcoords="offset points", xytext=(8, 4 if n % 2 == 0 else -12),
                                fontsize=8, color="tab:red")
            near += 1 if at_moon else 0
    axes[1].set_title("around the Moon")
    out = pl.save_figure(fig, os.path.join(d, "mission.png"))
    written.append(out)

    cont = block.get("continuation")
    if cont and cont.get("members"):
        mem = cont["members"]
        thrusts = [m["thrust_N"] for m in mem]
        lo, hi = math.log10(min(thrusts)), math.log10(max(thrusts))
        cmap = plt.get_cmap("viridis")
        fig, ax = plt.subplots(figsize=(9, 7))
        for m in mem:
            if m["isp_s"] != mem[-1]["isp_s"]:
                continue  # the Isp steps lie on top of each other; one Isp shown
            f = 0.0 if hi == lo else (math.log10(m["thrust_N"]) - lo) / (hi - lo)
            ax.plot(m["path"]["x_km"], m["path"]["y_km"], lw=0.8, color=cmap(f))
        ax.add_patch(plt.Circle((moon_x, 0), 1737.4, color="0.6", zorder=3))
        ax.add_patch(plt.Circle((earth_x, 0), 6378.1, color="tab:blue", alpha=0.5, zorder=3))
        ax.annotate("Earth", (earth_x, 0), textcoords="offset points", xytext=(6, 6))
        ax.annotate("Moon", (moon_x, 0), textcoords="offset points", xytext=(6, -12))
        draw_l1_l2(ax, mu, l_km)
        sm = plt.cm.ScalarMappable(cmap=cmap, norm=matplotlib.colors.LogNorm(min(thrusts), max(thrusts)))
        fig.colorbar(sm, ax=ax, label="T_max [N]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.3)
        ax.set_xlabel("x [km], rotating frame, barycentric")
        ax.set_ylabel("y [km]")
        ax.set_title(f"{name}: thrust continuation at Isp {mem[-1]['isp_s']:.0f} s, "
                     f"{max(thrusts):.0f} N down to {min(thrusts):.4g} N")
        out = pl.save_figure(fig, os.path.join(d, "family.png"))
        written.append(out)

        # The Fig 11 analogue: the member at the milestone thrust (the one nearest it at the
        # family's Isp), thrust arcs in red on the coasts, whole and around the Moon.
        at = milestone_member(mem, cont.get("milestone_N", 75.0))
        fig, axes = plt.subplots(1, 2, figsize=(15, 6.5))
        for k, ax in enumerate(axes):
            draw_path_with_burns(ax, at["path"], "coast", "thrust", 0.8, 2.0)
            draw_bodies(ax, zoom=k == 1)
            ax.set_xlabel("x [km], rotating frame, barycentric")
            ax.set_ylabel("y [km]")
        axes[0].legend(fontsize=8, loc="lower left")
        axes[0].set_title(f"{name}: member at T_max {at['thrust_N']:.4g} N, Isp "
                          f"{at['isp_s']:.0f} s\n{at['coast_arcs']} coast, {at['split_arcs']} split, "
                          f"{at['thrust_arcs']} thrust arcs; propellant {at['propellant_kg']:.0f} kg")
        axes[1].set_xlim(moon_x - 120000, moon_x + 120000)
        axes[1].set_ylim(-120000, 120000)
        axes[1].set_title("around the Moon")
        out = pl.save_figure(fig, os.path.join(d, "family_milestone.png"))
        written.append(out)

        fig, ax = plt.subplots(figsize=(8, 5))
        isps = sorted({m["isp_s"] for m in mem})
        for isp in isps:
            ms = [m for m in mem if m["isp_s"] == isp]
            ax.plot([m["thrust_N"] for m in ms], [m["propellant_kg"] for m in ms], "o-", ms=3,
                    label=f"Isp {isp:.0f} s")
        ax.axvline(cont.get("milestone_N", 75.0), color="k", lw=0.6, ls=":")
        ax.annotate(f"milestone {cont.get('milestone_N', 75.0):g} N", (cont.get("milestone_N", 75.0), 0),
                    xycoords=("data", "axes fraction"), xytext=(4, 8), textcoords="offset points", fontsize=8)
        ax.set_xscale("log")
        ax.invert_xaxis()
        ax.set_xlabel("T_max [N] (decreasing to the right)")
        ax.set_ylabel("propellant [kg]")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=8, ncol=2)
        reached = "reached" if cont.get("reached_milestone") else "NOT reached"
        ax.set_title(f"{name}: propellant along the family\n(milestone {reached}; lowest T_max "
                     f"{cont.get('lowest_thrust_N', 0):.4g} N)")
        out = pl.save_figure(fig, os.path.join(d, "family_propellant.png"))
        written.append(out)
    return written


def plot(d, res, cols):
    block = res.get("two_level_targeter", {})
    if block.get("case") == "l1_l2_low_thrust":
        return plot_low_thrust(d, res, block)
    if block.get("case") == "dro_mission":
        return plot_dro(d, res, block)
    written = []
    primer = block.get("optimization", {}).get("primer")
    if primer:
        written += plot_primer(d, primer, block.get("optimization", {}).get("status", "converged"))
    burns = [m for m in block.get("maneuvers", []) if m.get("duration_s", 0.0) > 0.0]
    if not burns or "moon_x_m" not in cols or "epoch_tdb_s" not in cols:
        return written
    t = cols["epoch_tdb_s"]
    on = cols.get("thrusting", [0.0] * len(t))
    for b in burns:
        t0 = b["ignition_tdb_s"]
        dur = b["duration_s"]
        pad = max(dur, 1800.0)
        idx = [i for i, ti in enumerate(t) if t0 - pad <= ti <= t0 + dur + pad]
        if len(idx) < 2:
            continue
        fig, axes = plt.subplots(1, 2, figsize=(11, 5))
        for ax, (a, c) in zip(axes, (("moon_x_m", "moon_y_m"), ("moon_x_m", "moon_z_m"))):
            x = [cols[a][i] / 1e3 for i in idx]
            y = [cols[c][i] / 1e3 for i in idx]
            ax.plot(x, y, lw=0.8, color="tab:blue", label="coast")
            # Thrusting stretches as solid red segments.
            for n, r in enumerate(runs_of([on[i] > 0.5 for i in idx])):
                rr = [r[0] - 1] + r if r[0] > 0 else r
                ax.plot([x[k] for k in rr], [y[k] for k in rr], lw=2.5, color="tab:red",
                        label="burn" if n == 0 else None)
            if moon_in_view(x, y, 1737.4):
                ax.add_patch(plt.Circle((0, 0), 1737.4, color="0.75", alpha=0.4, zorder=0))
            else:  # far from the Moon: the close-up stays on the burn
                far = min(math.hypot(u, v) for u, v in zip(x, y))
                ax.text(0.02, 0.02, f"Moon's centre {far:.0f} km away (not drawn)",
                        transform=ax.transAxes, fontsize=7, color="0.4")
            ax.set_aspect("equal", adjustable="datalim")
            pl.readable_ticks(ax)
            ax.grid(True, lw=0.3)
            ax.set_xlabel(a.replace("moon_", "").replace("_m", "") + " [km], Moon-centred ICRF")
            ax.set_ylabel(c.replace("moon_", "").replace("_m", "") + " [km]")
            ax.legend(fontsize=7)
        fig.suptitle(f"{b['name']}: {b.get('engine', '')} engine, {dur:.1f} s, "
                     f"ΔV {b['delta_v_mps'] / 1e3:.4f} km/s, propellant {b['propellant_kg']:.1f} kg")
        p = pl.save_figure(fig, os.path.join(d, f"burn_{b['name']}.png"), suptitle=True)
        written.append(p)
    return written
