"""scripts/plotlib.py: history stages, log-axis data, angle unwrapping, libration points."""
import math

import plotlib


def entry(it, c, s, note=""):
    return {"iteration": it, "constraint_norm": c, "step_norm": s, "note": note}


def test_history_drops_zero_and_missing_values_from_the_log_axis():
    hist = [entry(0, 1.0, 0.0), entry(1, 0.0, 0.5), entry(2, 1e-9, None), entry(3, -1.0, 1e-3)]
    d = plotlib.history_series(hist)
    assert d["text"] is None
    ys = [y for s in d["series"] for y in s["y"]]
    assert ys and all(y > 0.0 for y in ys)
    assert min(ys) >= 1e-9  # nothing clamped to a tiny positive number
    c = next(s for s in d["series"] if s["key"] == "constraint_norm")
    assert c["x"] == [0, 2] and c["y"] == [1.0, 1e-9]


def test_history_stages_are_separate_series_in_solver_order():
    # OPBURN: costate estimate (one entry), then the omega stage and the inverse-square stage,
    # each counting from 0.
    hist = [entry(0, 0.3, 0.0, "costate_estimate"),
            entry(0, 1.0, 0.0, "omega"), entry(1, 0.1, 0.2, "omega"), entry(2, 1e-6, 0.01, "omega"),
            entry(0, 0.5, 0.0, "inverse_square"), entry(1, 1e-8, 0.3, "inverse_square")]
    d = plotlib.history_series(hist)
    cons = [s for s in d["series"] if s["key"] == "constraint_norm"]
    assert [s["label"].split(", ")[1] for s in cons] == ["costate_estimate", "omega",
                                                         "inverse_square"]
    assert [len(s["x"]) for s in cons] == [1, 3, 2]
    for s in d["series"]:  # no series runs backwards
        assert all(b > a for a, b in zip(s["x"], s["x"][1:]))
    # stages side by side: each starts after the previous one
    assert [b[:2] for b in d["boundaries"]] == [(0, 0), (1, 3), (4, 5)]
    assert cons[2]["x"] == [4, 5]


def test_a_stage_with_only_zero_norms_is_named_but_not_drawn():
    hist = [entry(2, 0.0, 0.0, "costate_estimate"), entry(0, 1.0, 0.0, "omega"),
            entry(1, 0.1, 0.2, "omega")]
    d = plotlib.history_series(hist)
    assert {s["stage"] for s in d["series"]} == {1}
    assert d["boundaries"][0] == (0, 0, "costate_estimate (norms 0)")


def test_two_restarts_without_stage_notes_are_two_stages():
    hist = [entry(0, 1.0, 0.0, "level I converged"), entry(1, 0.1, 0.2, "step scaled by 0.5"),
            entry(0, 2.0, 0.0, "level I converged"), entry(1, 0.2, 0.1, "")]
    d = plotlib.history_series(hist)
    cons = [s for s in d["series"] if s["key"] == "constraint_norm"]
    assert len(cons) == 2
    assert [s["label"] for s in cons] == ["constraint-error norm, stage 1",
                                          "constraint-error norm, stage 2"]


def test_stages_are_named_by_the_note_their_entries_lead_with():
    # An optimization started from an impulsive seed: the seed's entries lead with "impulsive
    # seed", the finite optimization's with "finite", some with more after "; ".
    hist = [entry(0, 1.0, 0.0, "impulsive seed"), entry(1, 0.5, 2.0, "impulsive seed; restoration"),
            entry(2, 0.1, 1.0, "impulsive seed"),
            entry(0, 0.2, 0.0, "finite"), entry(1, 0.01, 0.5, "finite; restoration")]
    d = plotlib.history_series(hist)
    assert [b[2] for b in d["boundaries"]] == ["impulsive seed", "finite"]


def test_the_return_from_ipopts_restoration_phase_stays_in_its_stage():
    # Ipopt's first iteration after its restoration phase repeats the number of the last
    # restoration iteration; a new solve (a restart) repeating the last number is a stage.
    hist = [entry(0, 1.0, 0.0), entry(1, 0.5, 2.0, "restoration"), entry(2, 0.4, 1.0, "restoration"),
            entry(2, 0.3, 0.5), entry(3, 0.1, 0.2),
            entry(3, 0.2, 0.0), entry(4, 0.01, 0.1)]
    d = plotlib.history_series(hist)
    assert [b[:2] for b in d["boundaries"]] == [(0, 4), (5, 6)]
    # The same with the notes of a seeded optimization ("impulsive seed; restoration").
    seeded = [entry(0, 1.0, 0.0, "impulsive seed"), entry(1, 0.5, 2.0, "impulsive seed; restoration"),
              entry(1, 0.3, 0.5, "impulsive seed"), entry(2, 0.1, 0.2, "impulsive seed"),
              entry(0, 0.2, 0.0, "finite"), entry(1, 0.01, 0.5, "finite")]
    d = plotlib.history_series(seeded)
    assert [b[2] for b in d["boundaries"]] == ["impulsive seed", "finite"]
    assert [b[:2] for b in d["boundaries"]] == [(0, 3), (4, 5)]


def test_one_entry_history_is_a_text_not_a_point():
    d = plotlib.history_series([entry(2, 3.5e-13, 1.25e-10, "final corrector residual")])
    assert d["series"] == []
    assert "iteration 2" in d["text"] and "3.500e-13" in d["text"] and "1.250e-10" in d["text"]


def test_unwrap_deg_makes_an_azimuth_through_360_continuous():
    az = [350.0, 355.0, 359.5, 0.5, 5.0, math.nan, 10.0, 358.0]
    u = plotlib.unwrap_deg(az)
    steps = [abs(b - a) for a, b in zip(u, u[1:]) if not (math.isnan(a) or math.isnan(b))]
    assert max(steps) < 20.0
    assert u[3] == 360.5 and u[6] == 370.0 and u[7] == 358.0
    assert math.isnan(u[5])


def test_unwrap_deg_keeps_a_flip_through_the_vertical():
    # two landings whose thrust passes the vertical: the azimuth flips by 185 and by 175 deg
    a = plotlib.unwrap_deg([283.0, 285.0, 100.0, 101.0])
    b = plotlib.unwrap_deg([283.0, 285.0, 110.0, 111.0])
    assert a[-1] == 101.0 and b[-1] == 111.0


def test_libration_points_are_equilibria_of_the_rotating_frame():
    mu = 0.012150585609624  # Earth-Moon
    pts = plotlib.libration_points(mu)
    for name, (x, y) in pts.items():
        # gradient of the effective potential x^2/2 + y^2/2 + (1-mu)/r1 + mu/r2, written here
        r1 = math.hypot(x + mu, y)
        r2 = math.hypot(x - 1.0 + mu, y)
        gx = x - (1.0 - mu) * (x + mu) / r1**3 - mu * (x - 1.0 + mu) / r2**3
        gy = y - (1.0 - mu) * y / r1**3 - mu * y / r2**3
        assert abs(gx) < 1e-12 and abs(gy) < 1e-12, name
    # Earth-Moon values of Koon, Lo, Marsden & Ross, "Dynamical Systems, the Three-Body Problem
    # and Space Mission Design" (2011), Table 2.2 style figures for mu = 0.01215
    assert abs(pts["L1"][0] - 0.836915) < 2e-6
    assert abs(pts["L2"][0] - 1.155682) < 2e-6
    assert abs(pts["L3"][0] - (-1.005063)) < 2e-6
    assert pts["L1"][0] < 1.0 - mu < pts["L2"][0]


def test_split_runs_keeps_runs_apart():
    cols = {"t_s": [0.0, 1.0, 0.0, 1.0, 0.0, 1.0], "run": [-1.0, -1.0, 0.0, 0.0, 1.0, 1.0],
            "x": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]}
    runs = plotlib.split_runs(cols)
    assert sorted(runs) == [-1, 0, 1]
    assert runs[1]["x"] == [5.0, 6.0]
