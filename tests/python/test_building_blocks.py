"""The building blocks bound from the library: Kepler with its STM, Lambert with revolutions,
CR3BP periodic orbits, the descent guidance call. Each is checked against something it does
not compute itself: finite differences, propagation of the answer, the catalog, the command."""
import math

import numpy as np
import pytest

import targetkit
from conftest import run_cli, scenario

GM_EARTH = 3.986004418e14  # [m^3/s^2]
X_LEO = np.array([7000e3, 0.0, 0.0, 0.0, math.sqrt(GM_EARTH / 7000e3), 0.0])  # circular


def test_kepler_stm_matches_central_differences():
    x0 = np.array([7000e3, 1200e3, -300e3, -1.1e3, 7.2e3, 0.9e3])
    dt = 2500.0
    x, stm = targetkit.kepler_propagate_with_stm(GM_EARTH, x0, dt)
    assert stm.shape == (6, 6)
    np.testing.assert_array_equal(x, targetkit.kepler_propagate(GM_EARTH, x0, dt))
    fd = np.zeros((6, 6))
    for j in range(6):
        h = 1.0 if j < 3 else 1e-3
        e = np.zeros(6)
        e[j] = h
        fd[:, j] = (targetkit.kepler_propagate(GM_EARTH, x0 + e, dt)
                    - targetkit.kepler_propagate(GM_EARTH, x0 - e, dt)) / (2 * h)
    scale = np.abs(stm).max(axis=0)
    assert np.max(np.abs(fd - stm) / scale) < 1e-6


def test_kepler_one_period_returns_to_the_start():
    period = 2 * math.pi * math.sqrt(7000e3 ** 3 / GM_EARTH)
    x = targetkit.kepler_propagate(GM_EARTH, X_LEO, period)
    assert np.linalg.norm(x[:3] - X_LEO[:3]) < 1e-3


def test_lambert_arcs_reach_r2_in_tof():
    r1 = np.array([7000e3, 0.0, 0.0])
    r2 = np.array([-3000e3, 9000e3, 500e3])
    tof = 5.0 * 3600.0
    arcs = targetkit.lambert(r1, r2, tof, GM_EARTH, prograde=True, max_revolutions=2)
    assert arcs[0]["revolutions"] == 0
    assert [a["revolutions"] for a in arcs[1:]] == [1, 1, 2, 2][:len(arcs) - 1]
    assert len(arcs) >= 3  # at 5 h, the one-revolution pair exists
    for a in arcs:
        x = targetkit.kepler_propagate(GM_EARTH, np.concatenate([r1, a["v1"]]), tof)
        assert np.linalg.norm(x[:3] - r2) < 1e-6 * np.linalg.norm(r2)
        assert np.linalg.norm(x[3:] - a["v2"]) < 1e-6 * np.linalg.norm(a["v2"])


def test_lambert_bad_input_is_an_input_error():
    with pytest.raises(targetkit.InputError):
        targetkit.lambert([7000e3, 0, 0], [8000e3, 0, 0], 3600.0, GM_EARTH)  # collinear
    with pytest.raises(ValueError):
        targetkit.lambert([7000e3, 0, 0], [0, 8000e3, 0], -1.0, GM_EARTH)


def test_periodic_orbit_from_the_catalog_guess():
    # JPL Three-Body Periodic Orbits catalog, Earth-Moon L1 Lyapunov: x0 = 0.8116690587446858,
    # vy0 = 0.2546441964253769, period 2.942459730873401 (tests/propagation/test_events.cpp)
    mu = targetkit.cr3bp_system("earth-moon")["mu"]
    x0 = np.array([0.8116690587446858, 0, 0, 0, 0.25, 0])  # vy0 off by 0.0046
    o = targetkit.correct_periodic_orbit(mu, x0, 2.9, fixed="x0", planar=True)
    assert o["x0"][0] == 0.8116690587446858
    assert abs(o["x0"][4] - 0.2546441964253769) < 1e-9
    assert abs(o["period"] - 2.942459730873401) < 1e-8
    assert o["monodromy"].shape == (6, 6)
    assert o["stability_index"] > 1.0  # Lyapunov orbits are unstable


def test_halo_orbit_is_the_scenarios(tmp_path):
    code, doc, _, out = run_cli([scenario("earth-moon-l2-halo.yaml")], tmp_path)
    assert code == 0, out
    block = doc["periodic_orbit"]
    o = targetkit.halo_orbit(block["system"]["mu"], 2, "northern", "jacobi",
                             block["jacobi_constant"])
    np.testing.assert_allclose(o["x0"], block["initial_state_nd"], rtol=0, atol=1e-10)
    assert abs(o["period"] - block["period_nd"]) < 1e-10
    assert abs(o["stability_index"] - block["stability_index"]) < 1e-6 * block["stability_index"]


def test_non_convergence_is_a_numerical_error():
    mu = targetkit.cr3bp_system("earth-moon")["mu"]
    with pytest.raises(targetkit.NumericalError):
        targetkit.correct_periodic_orbit(mu, [0.5, 0, 0, 0, 0.1, 0], 1.0, planar=True,
                                         max_iterations=2)


def landing_calls(tmp_path, warm):
    code, doc, _, out = run_cli([scenario("lunar-landing.yaml"), "--set",
                                 f"guidance.warm_start={'true' if warm else 'false'}"],
                                tmp_path)
    assert code == 0, out
    return doc["landing_simulation"]


def call_of(c, thrust, previous=None, since=0.0):
    return targetkit.descent_guidance(c["position_m"], c["velocity_mps"], [0, 0, 100], [0, 0, -5],
                                      c["gravity_mps2"], thrust, previous=previous,
                                      since_previous=since)


def test_guidance_call_gives_the_simulations_answers(tmp_path):
    block = landing_calls(tmp_path, warm=True)
    calls = block["guidance_calls"]
    thrust = block["config"]["thrust_accel_mps2"]
    first = call_of(calls[0], thrust)
    assert first.ok and not first.warm_started
    assert first.time_of_flight == calls[0]["time_to_go_s"]
    assert first.performance_index == calls[0]["performance_index_to_go_mps"]
    assert abs(first.time_of_flight - block["first_call_optimum"]["time_of_flight_s"]) < 1e-9
    # the second call, warm-started from the first as the simulation did
    dt = calls[1]["t_s"] - calls[0]["t_s"]
    second = call_of(calls[1], thrust, previous=first, since=dt)
    assert second.warm_started == calls[1]["warm_started"] is True
    assert second.time_of_flight == calls[1]["time_to_go_s"]
    cold = call_of(calls[1], thrust)
    assert not cold.warm_started and cold.dual_iterations > 0
    assert abs(cold.time_of_flight - second.time_of_flight) < 1e-6
    # the command profile: a_T along the primer, |a_T| = thrust
    assert abs(np.linalg.norm(first.thrust_accel(0.0)) - thrust) < 1e-12 * thrust
    r, v = first.state_at(first.time_of_flight)
    np.testing.assert_allclose(r, [0, 0, 100], atol=2e-3)
    np.testing.assert_allclose(v, [0, 0, -5], atol=1e-4)


def test_guidance_bad_input():
    with pytest.raises(targetkit.InputError):
        targetkit.descent_guidance([0, 0, math.nan], [0, 0, 0], [0, 0, 0], [0, 0, 0],
                                   [0, 0, -1.6], 5.5)
    with pytest.raises(targetkit.InputError, match="velocity: expected 3 numbers"):
        targetkit.descent_guidance([0, 0, 6000], [0, 0], [0, 0, 0], [0, 0, 0], [0, 0, -1.6], 5.5)
    with pytest.raises(targetkit.InputError, match="gravity: expected 3 numbers"):
        targetkit.descent_guidance([0, 0, 6000], [0, 0, 0], [0, 0, 0], [0, 0, 0], np.zeros(4), 5.5)


def test_guidance_arguments_numpy_or_sequence_alike():
    r, v = targetkit.topocentric_state(3100.0, -21120.0, 6000.0, 350.0, -18.65, 104.0)
    a = targetkit.descent_guidance(r, v, np.array([0.0, 0, 100]), [0, 0, -5], (0, 0, -1.635), 5.5)
    b = targetkit.descent_guidance(tuple(r), list(v), [0, 0, 100], [0, 0, -5],
                                   np.array([0, 0, -1.635]), 5.5)
    c = targetkit.descent_guidance(np.array([r, r])[:, 0:3][1], v[::-1][::-1], [0, 0, 100],
                                   [0, 0, -5], [0, 0, -1.635], 5.5)  # strided views
    assert a.ok and a.time_of_flight == b.time_of_flight == c.time_of_flight
    # Rea & Bishop Table 1 state, printed east range, flat model: tau = 96.6614 s with Ipopt
    # within 0.05 s (docs/validation.md, powered descent)
    assert abs(a.time_of_flight - 96.6614) < 1e-4
