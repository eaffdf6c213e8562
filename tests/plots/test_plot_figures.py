"""scripts/plot.py and the kind scripts: the data each figure hands matplotlib, on hand-made
results shaped like `targetkit run`'s (docs/results.md)."""
import json
import math

import matplotlib.pyplot as plt
import pytest

import plotlib

plot = plotlib.load_sibling("plot")
landing = plotlib.load_sibling("plot_landing_simulation")
targeter = plotlib.load_sibling("plot_two_level_targeter")

MU = 0.01215058560962404
L_M = 389703264.8292776


def result(problem, block, history=(), maneuvers=(), name="t"):
    return {"problem": problem, "status": "converged", "scenario": {"name": name},
            "history": list(history), "maneuvers": list(maneuvers), problem: block}


def lyapunov_cols(n=60):
    # a planar loop around L1, barycentric rotating frame, metres
    xs = [(0.83 + 0.02 * math.cos(2 * math.pi * i / n)) * L_M for i in range(n + 1)]
    ys = [0.15 * math.sin(2 * math.pi * i / n) * L_M for i in range(n + 1)]
    return {"t_s": [1000.0 * i for i in range(n + 1)], "x_m": xs, "y_m": ys,
            "z_m": [0.0] * (n + 1), "jacobi": [3.1 + 1e-13 * i for i in range(n + 1)]}


def test_cr3bp_view_draws_the_moon_and_the_libration_points_and_no_flat_xz_panel():
    res = result("periodic_orbit", {"system": {"mu": MU, "length_m": L_M, "name": "earth-moon"}})
    (v,) = plot.trajectory_views(res, lyapunov_cols())
    assert "rotating" in v["title"] and "earth-centred" not in v["title"].lower()
    assert [b[0] for b in v["bodies"]] == ["Moon"]
    assert v["bodies"][0][1] == pytest.approx((1 - MU) * L_M / 1e3)
    names = [p[0] for p in v["libration_points"]]
    assert "L1" in names and "L2" in names
    l1 = dict((p[0], p[1]) for p in v["libration_points"])["L1"]
    assert l1 == pytest.approx(plotlib.libration_points(MU)["L1"][0] * L_M / 1e3)
    assert v["planar"]


def test_cr3bp_planar_orbit_figure_has_only_the_xy_panel(tmp_path):
    res = result("periodic_orbit", {"system": {"mu": MU, "length_m": L_M}})
    views = plot.trajectory_views(res, lyapunov_cols())
    plot.draw_trajectory(str(tmp_path), "t", "converged", views)
    assert (tmp_path / "trajectory.png").exists()
    fig, axes = plt.subplots(1, 2)
    plot.draw_view(axes[0], None, views[0])
    assert len(axes[0].lines) >= 3 and not axes[1].lines  # nothing drawn on an x-z panel
    plt.close(fig)


def test_3d_orbit_keeps_its_xz_panel():
    cols = lyapunov_cols()
    cols["z_m"] = [0.05 * L_M * math.sin(i) for i in range(len(cols["x_m"]))]
    res = result("periodic_orbit", {"system": {"mu": MU, "length_m": L_M}})
    assert not plot.trajectory_views(res, cols)[0]["planar"]


def test_cr3bp_propagate_is_not_titled_earth_centred():
    res = result("propagate", {"model": "cr3bp", "central_body": "earth"})
    (v,) = plot.trajectory_views(res, lyapunov_cols())
    assert "earth" not in v["title"].lower() and "rotating" in v["title"]
    assert v["bodies"] == []  # no Earth drawn at the barycentre


def test_targeter_cr3bp_system_in_km_is_read():
    res = result("two_level_targeter", {"case": "custom", "model": "CR3BP earth-moon",
                                        "system": {"mu": MU, "length_km": L_M / 1e3}})
    (v,) = plot.trajectory_views(res, lyapunov_cols())
    assert [b[0] for b in v["bodies"]] == ["Moon"]


def tei_cols():
    n = 100
    t = [600.0 * i for i in range(n + 1)]
    moon = [(3.0e6 + 5e7 * i / n, 1.0e6, 2.0e4 * i) for i in range(n + 1)]  # within the zoom
    earth = [(3.8e8 - 3.7e8 * i / n, -2e8 * (1 - i / n), 1e7 * math.sin(i / 10)) for i in
             range(n + 1)]
    cols = {"t_s": t, "epoch_tdb_s": [8e8 + v for v in t],
            "moon_x_m": [p[0] for p in moon], "moon_y_m": [p[1] for p in moon],
            "moon_z_m": [p[2] for p in moon], "x_m": [p[0] for p in earth],
            "y_m": [p[1] for p in earth], "z_m": [p[2] for p in earth]}
    return cols


def test_orion_views_mark_the_burns_and_the_entry_interface():
    mans = [{"name": "TEI-1", "start_s": 1200.0, "duration_s": 0.0},
            {"name": "TEI-2", "start_s": 30000.0, "duration_s": 0.0},
            {"name": "TEI-3", "start_s": 45300.0, "duration_s": 0.0}]
    res = result("two_level_targeter", {"central_body": "earth"}, maneuvers=mans)
    views = plot.trajectory_views(res, tei_cols())
    assert [v["title"].split(" ")[0] for v in views] == ["Moon-centred", "Earth-centred"]
    for v in views:
        assert [m[0] for m in v["marks"]] == ["TEI-1", "TEI-2", "TEI-3"]
        assert v["end_label"] == "entry interface"
    earth = views[1]
    # TEI-2 at t = 30000 s = sample 50: x = 3.8e8 - 3.7e8 / 2 m
    assert earth["marks"][1][1] == pytest.approx((3.8e8 - 1.85e8) / 1e3)


def test_propagate_r_m_becomes_altitude_in_km():
    r = [1737400.0 + 100e3 + 5e3 * math.sin(i) for i in range(50)]
    cols = {"t_s": [60.0 * i for i in range(50)], "r_m": r}
    res = result("propagate", {"model": "ephemeris", "central_body": "moon"})
    panels, tlabel = plot.profile_panels(res, cols)
    (p,) = panels
    assert "altitude" in p["label"] and "[km]" in p["label"]
    assert p["lines"][0]["y"][0] == pytest.approx(100.0)
    assert max(p["lines"][0]["y"]) < 106.0
    assert tlabel == "t [min]"


def three_runs_and_the_nominal():
    """trajectory.csv of landing_monte_carlo: the nominal flight (run -1), then runs 0, 1, 2,
    each with its own time from 0."""
    cols = {"t_s": [], "speed_mps": [], "run": []}
    for run in (-1, 0, 1, 2):
        for i in range(10):
            cols["t_s"].append(float(i))
            cols["speed_mps"].append(400.0 - 40.0 * i + run)
            cols["run"].append(float(run))
    return cols


def test_monte_carlo_profile_has_one_line_per_run():
    panels, _ = plot.profile_panels(result("landing_monte_carlo", {}), three_runs_and_the_nominal())
    lines = panels[0]["lines"]
    assert sorted(ln["run"] for ln in lines) == [-1, 0, 1, 2]
    for ln in lines:  # no line jumps back from the end of one run to the start of the next
        assert all(b > a for a, b in zip(ln["t"], ln["t"][1:]))


def test_monte_carlo_profile_png_draws_one_line_per_run(tmp_path):
    panels, tlabel = plot.profile_panels(result("landing_monte_carlo", {}),
                                         three_runs_and_the_nominal())
    got = capture(plot.draw_profile, str(tmp_path), "t", panels, tlabel)
    drawn = [ln for ln in got["lines"] if ln[0]]
    assert len(drawn) == 4  # three dispersed runs and the nominal flight
    for xs, _, _ in drawn:
        assert all(b > a for a, b in zip(xs, xs[1:]))


def test_monte_carlo_figure1_draws_one_line_per_run(tmp_path):
    cols = {c: [] for c in ("t_s", "range_m", "altitude_m", "thrust_azimuth_deg", "run")}
    for run in (-1, 0, 1, 2):
        for i in range(10):
            cols["t_s"].append(float(i))
            cols["range_m"].append(1000.0 - 100 * i)
            cols["altitude_m"].append(500.0 - 50 * i + run)
            cols["thrust_azimuth_deg"].append((350.0 + 3 * i) % 360.0)
            cols["run"].append(float(run))
    drawn = dict((panel[4], lines) for panel, lines in landing.figure1_lines(cols))
    assert len(drawn["(a) altitude vs range"]) == 4
    for _, _, az in drawn["(f) thrust azimuth"]:
        assert max(abs(b - a) for a, b in zip(az, az[1:])) < 10.0


def test_profile_unwraps_the_azimuth_per_run():
    cols = {"t_s": [0.0, 1.0, 2.0, 0.0, 1.0, 2.0], "run": [0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
            "thrust_azimuth_deg": [355.0, 359.0, 3.0, 10.0, 5.0, 358.0]}
    panels, _ = plot.profile_panels(result("landing_monte_carlo", {}), cols)
    runs = {ln["run"]: ln["y"] for ln in panels[0]["lines"]}
    assert runs[0] == [355.0, 359.0, 363.0]
    assert runs[1] == [10.0, 5.0, -2.0]


def test_jacobi_is_drawn_as_its_change():
    res = result("periodic_orbit", {"system": {"mu": MU, "length_m": L_M}})
    panels, tlabel = plot.profile_panels(res, lyapunov_cols())
    (p,) = panels
    assert p["lines"][0]["y"][0] == 0.0 and abs(p["lines"][0]["y"][-1] - 6e-12) < 1e-15
    assert tlabel == "t [h]"


def measured(measure, draw, *args):
    """measure(fig) of the figure draw(*args) saves, taken once plotlib.save_figure has laid it
    out and written it."""
    found = {}
    orig = plotlib.save_figure

    def save(fig, path, **kw):
        out = orig(fig, path, **kw)
        found["m"] = measure(fig)
        return out

    plotlib.save_figure = save
    try:
        draw(*args)
    finally:
        plotlib.save_figure = orig
    return found["m"]


def lines_and_texts(fig):
    ax = fig.axes[0]
    return {"lines": [(list(ln.get_xdata()), list(ln.get_ydata()), ln.get_label())
                      for ln in ax.lines],
            "texts": [t.get_text() for t in ax.texts]}


def capture(draw, *args):
    """The lines and texts of the first axes of the figure draw(*args) saves."""
    return measured(lines_and_texts, draw, *args)


def history_png(tmp_path, hist):
    return capture(plot.draw_history, str(tmp_path), "t", hist)


def test_history_png_draws_two_stages_as_two_lines_each(tmp_path):
    hist = [{"iteration": i, "constraint_norm": 10.0 ** -i, "step_norm": 0.1, "note": "omega"}
            for i in range(4)]
    hist += [{"iteration": i, "constraint_norm": 10.0 ** -(2 * i), "step_norm": 0.0 if i == 0
              else 0.2, "note": "inverse_square"} for i in range(3)]
    got = history_png(tmp_path, hist)
    drawn = [ln for ln in got["lines"] if ln[0] and not ln[2].startswith("_")]  # not the axvline
    assert len(drawn) == 4  # 2 stages x (constraint, step)
    for xs, ys, _ in drawn:
        assert all(y > 0 for y in ys)
        assert all(b > a for a, b in zip(xs, xs[1:]))


def test_history_png_of_one_entry_is_text(tmp_path):
    got = history_png(tmp_path, [{"iteration": 2, "constraint_norm": 6.5e-15, "step_norm": 4.9e-9,
                                  "note": ""}])
    assert not [ln for ln in got["lines"] if ln[0]]
    assert any("6.500e-15" in t for t in got["texts"])


def test_l1_l2_transfer_draws_l1_and_l2(tmp_path):
    path = {"x_km": [320000.0, 380000.0, 440000.0], "y_km": [0.0, 30000.0, 0.0],
            "thrusting": [0, 1, 0]}
    block = {"case": "l1_l2_low_thrust", "system": {"mu": MU, "length_km": L_M / 1e3},
             "stages": [{"name": "rotating-minimum-norm", "path": path, "iterations": 3,
                         "propellant_kg": 4.6, "status": "converged"}]}
    res = result("two_level_targeter", block)
    got = capture(targeter.plot_low_thrust, str(tmp_path), res, block)
    lp = plotlib.libration_points(MU)
    marks = [ln for ln in got["lines"] if len(ln[0]) == 1 and ln[1] == [0.0]]
    xs = [ln[0][0] for ln in marks]
    for name in ("L1", "L2"):
        assert any(abs(x - lp[name][0] * L_M / 1e3) < 1e-6 for x in xs), name


def test_plot_main_writes_every_generic_figure(tmp_path):
    res = result("periodic_orbit", {"system": {"mu": MU, "length_m": L_M}},
                 history=[{"iteration": 2, "constraint_norm": 1e-14, "step_norm": 1e-9,
                           "note": ""}])
    (tmp_path / "result.json").write_text(json.dumps(res))
    cols = lyapunov_cols()
    head = list(cols)
    rows = [",".join(repr(cols[h][i]) for h in head) for i in range(len(cols["t_s"]))]
    (tmp_path / "trajectory.csv").write_text(",".join(head) + "\n" + "\n".join(rows) + "\n")
    import sys
    argv = sys.argv
    sys.argv = ["plot.py", str(tmp_path)]
    try:
        assert plot.main() == 0
    finally:
        sys.argv = argv
    for f in ("trajectory.png", "history.png", "profile.png"):
        assert (tmp_path / f).stat().st_size > 0


def overlapping_tick_labels(fig):
    """Pairs of tick labels of one axis whose boxes overlap once the figure is drawn."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    bad = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        for axis in (ax.xaxis, ax.yaxis):
            boxes = [(t.get_text(), t.get_window_extent(renderer))
                     for t in axis.get_ticklabels() if t.get_visible() and t.get_text()]
            for i in range(len(boxes)):
                for j in range(i + 1, len(boxes)):
                    if boxes[i][1].overlaps(boxes[j][1]):
                        bad.append((boxes[i][0], boxes[j][0]))
    return bad


def tick_overlaps_of(draw, *args):
    return measured(overlapping_tick_labels, draw, *args)


def test_monte_carlo_final_errors_tick_labels_do_not_overlap(tmp_path):
    mc = plotlib.load_sibling("plot_landing_monte_carlo")
    rows = [{"total_range_m": 0.025 + 0.0003 * i, "altitude_m": 100.76 + 0.003 * i,
             "altitude_rate_mps": -4.8755 + 0.0002 * i, "horizontal_speed_mps": 0.0025 + 3e-5 * i,
             "time_of_flight_s": 102.0 + 0.025 * i, "performance_index_mps": 561.0 + 0.13 * i}
            for i in range(100)]
    assert tick_overlaps_of(mc.draw_final_errors, str(tmp_path), "t", rows) == []


def test_orion_earth_centred_tick_labels_do_not_overlap(tmp_path):
    mans = [{"name": "TEI-1", "start_s": 1200.0, "duration_s": 0.0}]
    res = result("two_level_targeter", {"central_body": "earth"}, maneuvers=mans)
    views = plot.trajectory_views(res, tei_cols())
    assert tick_overlaps_of(plot.draw_trajectory, str(tmp_path), "t", "converged", views) == []


def test_cr3bp_mission_view_draws_earth_and_moon_with_readable_ticks(tmp_path):
    # Earth to beyond the Moon and out of plane: long km labels on both panels
    n = 80
    cols = {"t_s": [1000.0 * i for i in range(n + 1)],
            "x_m": [(0.05 + 1.1 * i / n) * L_M for i in range(n + 1)],
            "y_m": [0.6 * math.sin(math.pi * i / n) * L_M for i in range(n + 1)],
            "z_m": [0.1 * math.sin(2 * math.pi * i / n) * L_M for i in range(n + 1)]}
    res = result("two_level_targeter", {"case": "custom", "model": "CR3BP earth-moon",
                                        "system": {"mu": MU, "length_km": L_M / 1e3}})
    views = plot.trajectory_views(res, cols)
    assert [b[0] for b in views[0]["bodies"]] == ["Earth", "Moon"]
    assert tick_overlaps_of(plot.draw_trajectory, str(tmp_path), "t", "converged", views) == []


def test_burn_close_up_leaves_out_a_far_moon():
    # TEI-2 of the auxiliary-engine plan: ~25000 km from the Moon, a few hundred km of samples
    x = [22200.0 + 10.0 * i for i in range(20)]
    y = [-12100.0 - 12.0 * i for i in range(20)]
    assert not targeter.moon_in_view(x, y, 1737.4)
    # TEI-1 passes over the Moon
    assert targeter.moon_in_view([-1400.0, 0.0, 1200.0], [2300.0, -700.0, -1400.0], 1737.4)


def test_a_low_thrust_plan_of_many_arcs_is_not_named_arc_by_arc():
    mans = [{"name": f"P{i}", "start_s": 1000.0 * i, "duration_s": 500.0} for i in range(1, 25)]
    res = result("two_level_targeter", {"case": "custom", "model": "CR3BP earth-moon"},
                 maneuvers=mans)
    (v,) = plot.trajectory_views(res, lyapunov_cols())
    assert v["marks"] == []


def axes_under_the_suptitle(fig):
    """Axes (with their titles and tick labels) that reach into the suptitle."""
    renderer = fig.canvas.get_renderer()
    title = fig._suptitle.get_window_extent(renderer)
    return [ax.get_title() or "axes" for ax in fig.axes
            if ax.get_visible() and ax.get_tightbbox(renderer).overlaps(title)]


def suptitle_overlaps(draw, *args):
    return measured(axes_under_the_suptitle, draw, *args)


def test_suptitle_is_not_drawn_over_the_first_panel(tmp_path):
    # the seven panels of a landing Monte Carlo profile.png
    cols = three_runs_and_the_nominal()
    for c in ("flight_path_angle_deg", "thrust_pitch_deg", "thrust_azimuth_deg",
              "angle_of_attack_deg", "time_to_go_s", "thrust_accel_mps2"):
        cols[c] = [float(i % 10) for i in range(len(cols["t_s"]))]
    panels, tlabel = plot.profile_panels(result("landing_monte_carlo", {}), cols)
    assert len(panels) == 7
    assert suptitle_overlaps(plot.draw_profile, str(tmp_path), "t", panels, tlabel) == []
    # and a figure whose panels have titles of their own
    views = plot.trajectory_views(result("two_level_targeter", {"central_body": "earth"}),
                                  tei_cols())
    assert suptitle_overlaps(plot.draw_trajectory, str(tmp_path), "t", "converged", views) == []


def test_dro_family_draws_the_milestone_member_with_its_thrust_arcs(tmp_path):
    # three members at Isp 3000 s; the one at the 75 N milestone is drawn, its thrust run in red
    def member(t, thrusting):
        n = len(thrusting)
        return {"thrust_N": t, "isp_s": 3000.0, "propellant_kg": 2500.0, "coast_arcs": 17,
                "split_arcs": 1, "thrust_arcs": 9, "iterations": 3,
                "path": {"x_km": [300000.0 + 1000.0 * i for i in range(n)],
                         "y_km": [50.0 * i for i in range(n)], "thrusting": thrusting}}
    flags = [0, 0, 1, 1, 1, 0, 0, 0]
    block = {"system": {"mu": MU, "length_km": L_M / 1e3},
             "continuation": {"milestone_N": 75.0, "reached_milestone": True,
                              "lowest_thrust_N": 60.0,
                              "members": [member(200.0, [0] * 8), member(75.0, flags),
                                          member(60.0, [0] * 8)]}}
    res = result("two_level_targeter", block)
    written = targeter.plot_dro(str(tmp_path), res, block)
    assert str(tmp_path / "family_milestone.png") in written
    assert (tmp_path / "family_milestone.png").stat().st_size > 0


def test_dro_milestone_member_is_the_nearest_in_log_thrust_at_the_last_isp():
    def m(t, isp=3000.0):
        return {"thrust_N": t, "isp_s": isp}
    assert targeter.milestone_member([m(200.0), m(75.0), m(60.0)], 75.0)["thrust_N"] == 75.0
    # ln(80/75) = 0.065 > ln(75/72) = 0.041
    assert targeter.milestone_member([m(80.0), m(72.0)], 75.0)["thrust_N"] == 72.0
    # an Isp step at 75 N is not the thrust family's member
    assert targeter.milestone_member([m(75.0, 316.0), m(90.0), m(50.0)], 75.0)["thrust_N"] == 90.0


def test_history_png_of_an_optimizer_draws_its_objective(tmp_path):
    hist = [{"iteration": i, "constraint_norm": 10.0 ** -i, "step_norm": 1.0, "note": "",
             "objective": 1243.0 - 10.0 * i} for i in range(5)]

    def panels(fig):
        return [(ax.get_ylabel(), [list(ln.get_ydata()) for ln in ax.lines]) for ax in fig.axes]

    got = measured(panels, plot.draw_history, str(tmp_path), "t", hist, "ΔV sum [m/s]")
    assert len(got) == 2
    label, lines = got[1]
    assert label == "ΔV sum [m/s]"
    assert lines == [[1243.0 - 10.0 * i for i in range(5)]]
    # without an objective name (not an optimizer's history) the figure has one panel
    assert len(measured(panels, plot.draw_history, str(tmp_path), "t", hist)) == 1


def test_dro_mission_of_an_optimization_draws_the_optimum_and_its_burns(tmp_path):
    n = 8
    flags = [0, 1, 1, 0, 0, 0, 1, 0]

    def path(y0):
        return {"x_km": [300000.0 + 1000.0 * i for i in range(n)],
                "y_km": [y0 + 50.0 * i for i in range(n)], "thrusting": flags}
    burns = [{"name": "DRI", "delta_v_mps": 98.0}, {"name": "DRD", "delta_v_mps": 97.7}]
    opt = {"path": path(20000.0), "feasible": 4090.08, "optimal": 4085.26, "iterations": 14,
           "status": "converged",
           "maneuvers": [{"name": "DRI", "optimal_delta_v_mps": 97.66},
                         {"name": "DRD", "optimal_delta_v_mps": 96.20}]}
    block = {"system": {"mu": MU, "length_km": L_M / 1e3},
             "finite": {"path": path(0.0), "burns": burns, "iterations": 1},
             "optimization": opt}

    def drawn(fig):
        ax = fig.axes[0]
        return {"title": ax.get_title(), "labels": [ln.get_label() for ln in ax.lines],
                "texts": [t.get_text() for t in ax.texts],
                "blue_y0": [ln.get_ydata()[0] for ln in ax.lines
                            if ln.get_label() == "optimized mission (coast)"]}

    got = measured(drawn, targeter.plot_dro, str(tmp_path), result("two_level_targeter", block),
                   block)
    assert "optimized mission" in got["title"] and "4085.3 kg" in got["title"]
    assert "targeter's feasible mission" in got["labels"]
    assert got["blue_y0"] == [20000.0]  # the optimum's path, not the feasible one
    assert "DRD 96 m/s" in got["texts"]  # the optimum's burns
