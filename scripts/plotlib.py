"""Data preparation shared by the plot scripts (scripts/plot.py and the plot_<kind>.py it loads).

Every function here turns result.json / trajectory.csv content into the numbers a figure draws,
without drawing, so that tests/plots can check what is handed to matplotlib.
"""
import importlib.util
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def load_sibling(stem):
    """Imports scripts/<stem>.py (the plot scripts are files, not an installed package)."""
    spec = importlib.util.spec_from_file_location(stem, os.path.join(HERE, stem + ".py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def positive_points(xs, ys):
    """The (x, y) pairs a log y axis can show: y finite and > 0 (zeros and missing values
    dropped, never clamped)."""
    keep = [(x, y) for x, y in zip(xs, ys) if finite(y) and y > 0.0]
    return [p[0] for p in keep], [p[1] for p in keep]


def history_stages(hist):
    """Splits result.json's history[] into the solver's stages.

    A stage ends where the iteration number does not increase (OPBURN's costate estimate, ω
    and inverse-square stages and the members of a thrust continuation each count from 0),
    except where Ipopt comes back from its restoration phase: that entry repeats the number of
    the last restoration iteration (note "restoration", or "...; restoration") within the same
    solve.
    Returns [{"label", "entries"}]; the label is the note every entry of the stage carries
    (OPBURN names its stage there), or the part before "; " that every note shares (an
    optimization started from an impulsive seed: "impulsive seed; restoration"), otherwise
    "stage k"."""
    def restoration(entry):
        return "restoration" in str(entry.get("note", "")).split("; ")

    stages = []
    for h in hist:
        last = stages[-1]["entries"][-1] if stages else None
        back = (last is not None and h["iteration"] == last["iteration"] and restoration(last)
                and not restoration(h))
        if last is None or (h["iteration"] <= last["iteration"] and not back):
            stages.append({"entries": []})
        stages[-1]["entries"].append(h)
    for k, s in enumerate(stages):
        notes = {str(h.get("note", "")) for h in s["entries"]}
        leads = {n.split("; ")[0] for n in notes}
        note = notes.pop() if len(notes) == 1 else (leads.pop() if len(leads) == 1 else "")
        s["label"] = note if note else f"stage {k + 1}"
    return stages


HISTORY_KEYS = (("constraint_norm", "constraint-error norm"), ("step_norm", "step norm"))


def history_series(hist):
    """What history.png draws.

    Returns {"text": str or None, "series": [...], "boundaries": [...]}. With one entry the
    figure is a text (one value has no trend). Otherwise one series per stage and quantity:
    {"stage", "key", "label", "x", "y"} with x the iteration (several stages: the running entry
    index over all stages, side by side in the order the solver ran them) and only the positive
    values of y (a log axis); "boundaries" are (first x, last x, label) of each stage when there
    are several."""
    if not hist:
        return {"text": None, "series": [], "boundaries": []}
    if len(hist) == 1:
        h = hist[0]
        parts = [f"iteration {h['iteration']}"]
        for key, label in HISTORY_KEYS:
            v = h.get(key)
            if finite(v):
                parts.append(f"{label} {v:.3e}")
        note = str(h.get("note", ""))
        if note:
            parts.append(note)
        return {"text": "one history entry:\n" + "\n".join(parts), "series": [],
                "boundaries": []}
    stages = history_stages(hist)
    series, boundaries = [], []
    x0 = 0
    for k, s in enumerate(stages):
        # One stage: its own iteration numbers; several: side by side.
        xs = ([h["iteration"] for h in s["entries"]] if len(stages) == 1 else
              list(range(x0, x0 + len(s["entries"]))))
        drawn = 0
        for key, label in HISTORY_KEYS:
            x, y = positive_points(xs, [h.get(key) for h in s["entries"]])
            if x:
                drawn += 1
                series.append({"stage": k, "key": key,
                               "label": f"{label}, {s['label']}" if len(stages) > 1 else label,
                               "x": x, "y": y})
        if len(stages) > 1:
            # A stage without a positive norm (OPBURN's costate estimate writes zeros) is named
            # on the axis and said to have nothing on the log scale.
            boundaries.append((xs[0], xs[-1], s["label"] if drawn else s["label"] + " (norms 0)"))
        x0 += len(s["entries"])
    return {"text": None, "series": series, "boundaries": boundaries}


def split_runs(cols):
    """{run id: {column: [values]}}; a result without a `run` column is one nominal run (-1).
    landing_monte_carlo writes the nominal flight as run -1 (-2: the nominal flight to the
    primary target of a divert) and the dispersed runs as 0, 1, ..."""
    n = len(cols.get("t_s", []))
    runs = cols.get("run", [-1.0] * n)
    out = {}
    for i in range(n):
        r = int(runs[i]) if not math.isnan(runs[i]) else -1
        d = out.setdefault(r, {})
        for k, v in cols.items():
            d.setdefault(k, []).append(v[i])
    return out


def unwrap_deg(values, wrap_step_deg=270.0):
    """An angle in degrees made continuous through 0/360: a step of more than wrap_step_deg
    between neighbouring samples is taken as a wrap and removed. A step near 180 deg (a thrust
    azimuth when the thrust passes through the vertical and the azimuth flips) is a real jump
    and kept, so that runs flipping by 175 and by 185 deg end at the same azimuth. NaN samples
    stay NaN and do not break the chain."""
    out, prev, shift = [], None, 0.0
    for v in values:
        if not finite(v):
            out.append(math.nan)
            continue
        if prev is not None:
            d = v - prev
            if d > wrap_step_deg:
                shift -= 360.0
            elif d < -wrap_step_deg:
                shift += 360.0
        prev = v
        out.append(v + shift)
    return out


def libration_points(mu, tol=1e-14):
    """L1..L5 of the circular restricted three-body problem with mass ratio mu, nondimensional,
    rotating frame with the origin at the barycentre, the larger primary at x = -mu and the
    smaller at x = 1 - mu (docs/frames.md). The collinear points are the roots on the x axis of
    f(x) = x - (1-mu)(x+mu)/|x+mu|^3 - mu(x-1+mu)/|x-1+mu|^3, found by Newton's method from
    Hill's-sphere guesses; L4 and L5 close equilateral triangles with the primaries.
    Returns {"L1": (x, y), ...}."""
    def f(x):
        r1, r2 = abs(x + mu), abs(x - 1.0 + mu)
        return x - (1.0 - mu) * (x + mu) / r1**3 - mu * (x - 1.0 + mu) / r2**3

    def df(x):
        r1, r2 = abs(x + mu), abs(x - 1.0 + mu)
        return 1.0 + 2.0 * (1.0 - mu) / r1**3 + 2.0 * mu / r2**3

    g = (mu / 3.0) ** (1.0 / 3.0)
    out = {}
    for name, x in (("L1", 1.0 - mu - g), ("L2", 1.0 - mu + g), ("L3", -1.0 - 5.0 * mu / 12.0)):
        for _ in range(100):
            dx = f(x) / df(x)
            x -= dx
            if abs(dx) < tol:
                break
        else:
            raise ArithmeticError(f"{name} of mu = {mu}: Newton did not converge")
        out[name] = (x, 0.0)
    out["L4"] = (0.5 - mu, math.sqrt(3.0) / 2.0)
    out["L5"] = (0.5 - mu, -math.sqrt(3.0) / 2.0)
    return out


def is_planar(zs, xs, ys, rel=1e-9):
    """True when every z is negligible against the extent in x and y (a planar orbit)."""
    zf = [abs(z) for z in zs if finite(z)]
    if not zf:
        return True
    span = max(max(v for v in xs if finite(v)) - min(v for v in xs if finite(v)),
               max(v for v in ys if finite(v)) - min(v for v in ys if finite(v)), 1e-300)
    return max(zf) <= rel * span


def readable_ticks(ax, nbins=5, which="xy"):
    """At most about nbins labelled ticks per axis and no offset text, so that long numbers
    (hundreds of thousands of km, a Moon radius in m) do not run into each other."""
    from matplotlib.ticker import MaxNLocator, ScalarFormatter

    for axis in [a for n, a in (("x", ax.xaxis), ("y", ax.yaxis)) if n in which]:
        if axis.get_scale() != "linear":
            continue
        axis.set_major_locator(MaxNLocator(nbins=nbins))
        fmt = ScalarFormatter(useOffset=False)
        fmt.set_powerlimits((-4, 6))
        axis.set_major_formatter(fmt)


def save_figure(fig, path, suptitle=False, dpi=110):
    """Lays the figure out, moves the panels down when the suptitle would overlap the first row
    (tight_layout alone can draw it over a panel's title), writes the figure and closes it;
    returns path."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    title = getattr(fig, "_suptitle", None) if suptitle else None
    if title is not None:
        renderer = fig.canvas.get_renderer()
        inv = fig.transFigure.inverted()
        bottom_of_title = title.get_window_extent(renderer).transformed(inv).y0
        tops = [ax.get_tightbbox(renderer).transformed(inv).y1 for ax in fig.axes
                if ax.get_visible()]
        overlap = max(tops, default=0.0) - bottom_of_title
        gap = 0.08 / fig.get_figheight()  # 0.08 in between the title and the panels
        if overlap > -gap:
            fig.subplots_adjust(top=fig.subplotpars.top - overlap - gap)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
