#!/usr/bin/python3
"""Cost of one powered-descent guidance call through Python above the same call from C++.

Rea & Bishop's Table 1 state (east range -21120 m, as BM_GuidanceCall/0 of bench_descent), a_T
5.5 m/s^2, gravity (0, 0, -1.635) m/s^2. The C++ figure is the call looped inside the module
(_time_guidance_cpp, the same inputs, no Python in the loop); the Python figure is
targetkit.descent_guidance called from a Python loop, with numpy arrays and with tuples.
The four timings alternate within each of `--repeats` rounds of `--calls` calls (so that a
change of machine load hits them alike); the minimum over the rounds is reported, the median
beside it.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_guidance_overhead.py
"""
import argparse
import statistics
import time

import numpy as np

import targetkit


def per_call(f, calls):
    t0 = time.perf_counter()
    for _ in range(calls):
        f()
    return (time.perf_counter() - t0) / calls


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=40)
    a = ap.parse_args()
    r, v = targetkit.topocentric_state(3100.0, -21120.0, 6000.0, 350.0, -18.65, 104.0)
    rt, vt, g = np.array([0.0, 0.0, 100.0]), np.array([0.0, 0.0, -5.0]), np.array([0, 0, -1.635])
    tr, tv, trt, tvt, tg = (tuple(x) for x in (r, v, rt, vt, g))
    s = targetkit.descent_guidance(r, v, rt, vt, g, 5.5)
    assert s.ok, s.reason

    def cpp():
        return targetkit._core._time_guidance_cpp(r, v, rt, vt, g, 5.5, a.calls)

    def py_numpy():
        return per_call(lambda: targetkit.descent_guidance(r, v, rt, vt, g, 5.5), a.calls)

    def py_tuple():
        return per_call(lambda: targetkit.descent_guidance(tr, tv, trt, tvt, tg, 5.5), a.calls)

    def py_empty():  # the Python loop and lambda alone
        return per_call(lambda: None, a.calls)

    runs = {"cpp": cpp, "python_numpy": py_numpy, "python_tuple": py_tuple, "loop": py_empty}
    times = {k: [] for k in runs}
    for f in runs.values():
        f()  # warm-up
    for _ in range(a.repeats):
        for k, f in runs.items():
            times[k].append(f() * 1e6)
    best = {k: min(v) for k, v in times.items()}
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"guidance call (tau = {s.time_of_flight:.3f} s), {a.repeats} rounds of {a.calls} calls, "
          "min (median) per call:")
    print(f"  C++ (looped in the module)   {best['cpp']:7.3f} us ({med['cpp']:.3f})")
    for k in ("python_numpy", "python_tuple"):
        print(f"  Python, {k[7:]:<6} arguments   {best[k]:7.3f} us ({med[k]:.3f})   overhead "
              f"{best[k] - best['cpp']:6.3f} us ({med[k] - med['cpp']:.3f}); the Python loop "
              f"alone {best['loop']:.3f} us")


if __name__ == "__main__":
    main()
