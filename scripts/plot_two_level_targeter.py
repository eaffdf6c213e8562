"""Close-ups of each finite burn of a two_level_targeter result (Scarritt, Marchand & Weeks
Figs 4-6 and 8-10): the Moon-centred trajectory around each burn, thrusting samples in red.
Writes burn_<name>.png per burn; nothing for an impulsive plan."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def plot(d, res, cols):
    block = res.get("two_level_targeter", {})
    burns = [m for m in block.get("maneuvers", []) if m.get("duration_s", 0.0) > 0.0]
    if not burns or "moon_x_m" not in cols or "epoch_tdb_s" not in cols:
        return []
    t = cols["epoch_tdb_s"]
    on = cols.get("thrusting", [0.0] * len(t))
    written = []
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
            th = [k for k, i in enumerate(idx) if on[i] > 0.5]
            # Thrusting stretches as solid red segments.
            runs, cur = [], []
            for k in th:
                if cur and k != cur[-1] + 1:
                    runs.append(cur)
                    cur = []
                cur.append(k)
            if cur:
                runs.append(cur)
            for n, r in enumerate(runs):
                rr = [r[0] - 1] + r if r[0] > 0 else r
                ax.plot([x[k] for k in rr], [y[k] for k in rr], lw=2.5, color="tab:red",
                        label="burn" if n == 0 else None)
            ax.add_patch(plt.Circle((0, 0), 1737.4, color="0.75", alpha=0.4, zorder=0))
            ax.set_aspect("equal", adjustable="datalim")
            ax.grid(True, lw=0.3)
            ax.set_xlabel(a.replace("moon_", "").replace("_m", "") + " [km], Moon-centred ICRF")
            ax.set_ylabel(c.replace("moon_", "").replace("_m", "") + " [km]")
            ax.legend(fontsize=7)
        fig.suptitle(f"{b['name']}: {b.get('engine', '')} engine, {dur:.1f} s, "
                     f"ΔV {b['delta_v_mps'] / 1e3:.4f} km/s, propellant {b['propellant_kg']:.1f} kg")
        fig.tight_layout()
        p = os.path.join(d, f"burn_{b['name']}.png")
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)
    return written
