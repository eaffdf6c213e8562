"""Figure of a `targetkit run` sweep (result.json with problem "sweep" and sweep.csv): each
numeric result column (total_dv_mps when any point has maneuvers, then the sweep's `columns`)
against the first axis, one line per combination of the other axes; points that did not exit 0
are marked with a red cross on the axis. Called by scripts/plot.py as plot(dir, result, columns).
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotlib as pl  # noqa: E402


def _number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def plot(d, res, cols):
    block = res.get("sweep", {})
    axes = block.get("axes", [])
    path = os.path.join(d, "sweep.csv")
    if not axes or not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        reader = csv.reader(f)
        head = next(reader)
        rows = list(reader)
    # Axis columns follow "point"; result columns follow wall_time_s (names may repeat).
    first_result = head.index("wall_time_s") + 1
    status_col = head.index("status")
    exit_col = head.index("exit_code")
    ycols = []
    dv = head.index("total_dv_mps")
    if any((_number(r[dv]) or 0.0) != 0.0 for r in rows):
        ycols.append(dv)
    for c in range(first_result, len(head) - 1):
        if any(_number(r[c]) is not None for r in rows) and head[c] != "iterations":
            ycols.append(c)
    if not ycols:
        return []
    xs_text = [r[1] for r in rows]
    numeric_x = all(_number(x) is not None for x in xs_text)
    categories = list(dict.fromkeys(xs_text))

    def xpos(text):
        return _number(text) if numeric_x else categories.index(text)

    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[2:1 + len(axes)]), []).append(r)
    name = res.get("scenario", {}).get("name", "")
    fig, axs = plt.subplots(len(ycols), 1, figsize=(8, 3.2 * len(ycols)), sharex=True,
                            squeeze=False)
    for ax, c in zip(axs[:, 0], ycols):
        for key, grp in groups.items():
            ok = [r for r in grp if r[exit_col] == "0" and _number(r[c]) is not None]
            label = ", ".join(f"{a}={v}" for a, v in zip(axes[1:], key)) or None
            ax.plot([xpos(r[1]) for r in ok], [_number(r[c]) for r in ok], "o-", ms=4,
                    label=label)
        bad = [r for r in rows if r[exit_col] != "0"]
        if bad:
            ax.plot([xpos(r[1]) for r in bad], [0.03] * len(bad), "x", color="tab:red", ms=8,
                    transform=ax.get_xaxis_transform(), clip_on=False,
                    label="not solved: " + ", ".join(sorted({r[status_col] for r in bad})))
        ax.set_ylabel(head[c], fontsize=8)
        ax.grid(True, lw=0.3)
        if ax.get_legend_handles_labels()[0]:  # one curve and no failures: no legend
            ax.legend(fontsize=7)
    last = axs[-1][0]
    last.set_xlabel(axes[0])
    if not numeric_x:
        last.set_xticks(range(len(categories)))
        # Long values (epochs) are turned so that they do not overlap.
        long_labels = max((len(str(c)) for c in categories), default=0) > 10
        last.set_xticklabels(categories, rotation=25 if long_labels else 0,
                             ha="right" if long_labels else "center", fontsize=8)
    solved = block.get("solved", 0)
    fig.suptitle(f"{name}: sweep over {', '.join(axes)} ({solved}/{len(rows)} points solved)")
    p = pl.save_figure(fig, os.path.join(d, "sweep.png"), suptitle=True)
    return [p]
