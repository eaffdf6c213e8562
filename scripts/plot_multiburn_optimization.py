"""OPBURN multiple-burn solution (NASA TN D-7882): when the run used a thrust continuation, sum dV
of every converged solve and the iterations of every solve (failed steps in red) against
thrust-to-weight. The altitude / primer profile and the iteration history come from plot.py.
Called by scripts/plot.py as plot(dir, result_json_dict, columns_dict).
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotlib as pl  # noqa: E402


def plot(d, res, cols):
    block = res.get("multiburn_optimization", {})
    name = res.get("scenario", {}).get("name", "")
    written = []
    cont = block.get("thrust_continuation", [])
    if cont:
        ok = [c for c in cont if c["status"] == "converged"]
        bad = [c for c in cont if c["status"] != "converged"]
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
        a1.plot([c["thrust_to_weight"] for c in ok], [c["total_dv_mps"] for c in ok], "o-",
                ms=3, lw=0.9, label="converged")
        a1.set_ylabel("sum dV [m/s]")
        a1.set_xscale("log")
        a1.grid(True, lw=0.3)
        a1.legend(fontsize=8)
        a2.plot([c["thrust_to_weight"] for c in ok], [c["iterations"] for c in ok], "s", ms=3)
        if bad:
            a2.plot([c["thrust_to_weight"] for c in bad], [c["iterations"] for c in bad], "x",
                    color="tab:red", label="failed step (retried shorter)")
            a2.legend(fontsize=8)
        a2.set_ylabel("iterations")
        a2.set_xlabel("thrust-to-weight T/(m0 g0)")
        a2.grid(True, lw=0.3)
        fig.suptitle(f"{name}: continuation in thrust")
        p = pl.save_figure(fig, os.path.join(d, "continuation.png"), suptitle=True)
        written.append(p)
    return written
