"""targetkit.propagate: a state in a chosen model (two-body, two-body + J2, Sun-Earth-Moon point
masses, CR3BP). Checked against the command's propagate kind on the same problem (to the last
digit), the closed-form Kepler solution, central differences of its own states (the STM), and
a periodic orbit closing after its period."""
import math

import numpy as np
import pytest

import targetkit
from conftest import run_cli, scenario

GM_EARTH = 3.98600435507e14  # [m^3/s^2], DE440 (Park et al. 2021: 398600.435507 km^3/s^2)

# scenarios/lunar-orbit-propagate.yaml (Scarritt, Marchand & Weeks section IV state)
LUNAR_R_KM = np.array([-1236.7970783385588, 1268.1142350088496, 468.38317094160635])
LUNAR_V_KMPS = np.array([0.0329108058365355, 0.589269803607714, -1.528058717568413])


def assert_cli_final(block, r):
    """The CLI's final state and STM (propagate block) equal the Python call's, digit for digit."""
    fin = block["final_state"]
    assert fin["position_m"] == list(r["final_state"][:3])
    assert fin["velocity_mps"] == list(r["final_state"][3:])
    assert block["stm"] == [list(row) for row in r["final_stm"]]
    assert block["integrator"]["steps"] == r["steps"]
    assert block["integrator"]["rejected_steps"] == r["rejected_steps"]


def test_ephemeris_model_is_the_clis_lunar_orbit(tmp_path):
    # the whole day in one propagation, as propagate() does it; propagate() evaluates the
    # ephemeris directly, the CLI through its Hermite cache unless told not to
    code, doc, _, out = run_cli([scenario("lunar-orbit-propagate.yaml"), "--set", "samples=1",
                                 "--set", "model.ephemeris_cache_step_s=0"], tmp_path)
    assert code == 0, out
    r = targetkit.propagate(np.concatenate([LUNAR_R_KM * 1000.0, LUNAR_V_KMPS * 1000.0]), 86400.0,
                            model="ephemeris", central_body="moon", third_bodies=["earth", "sun"],
                            epoch="2024-04-04T15:30:00 TDT", stm=True, rel_tol=1e-12,
                            abs_tol=1e-9)
    assert r["model"] == "ephemeris"
    assert_cli_final(doc["propagate"], r)


def write(path, text):
    path.write_text(text)
    return str(path)


def test_two_body_j2_is_the_clis(tmp_path):
    f = write(tmp_path / "leo.yaml", """
name: leo-j2
problem: propagate
model: {type: two_body, central_body: earth, j2: true}
initial_state: {position_km: [7000, 0, 100], velocity_kmps: [0, 6.5, 3.8]}
duration_s: 20000
stm: true
samples: 1
""")
    code, doc, _, out = run_cli([f], tmp_path / "out")
    assert code == 0, out
    r = targetkit.propagate(np.array([7000.0, 0, 100, 0, 6.5, 3.8]) * 1000.0, 20000.0, j2=True,
                            stm=True)
    assert_cli_final(doc["propagate"], r)


def test_cr3bp_is_the_clis(tmp_path):
    f = write(tmp_path / "cr3bp.yaml", """
name: cr3bp
problem: propagate
model: {type: cr3bp, system: earth-moon}
initial_state: {position_nd: [0.82, 0, 0.05], velocity_nd: [0, 0.18, 0]}
duration_nd: 2.5
stm: true
samples: 1
""")
    code, doc, _, out = run_cli([f], tmp_path / "out")
    assert code == 0, out
    sys = targetkit.cr3bp_system("earth-moon")
    r = targetkit.propagate([0.82, 0, 0.05, 0, 0.18, 0], 2.5, model="cr3bp", system="earth-moon",
                            stm=True)
    fin = doc["propagate"]["final_state"]
    # the CLI writes SI: nondimensional times L* (positions) and L*/T* (velocities)
    assert fin["position_m"] == list(r["final_state"][:3] * sys["length_m"])
    assert fin["velocity_mps"] == list(r["final_state"][3:] * sys["velocity_mps"])
    assert doc["propagate"]["stm"] == [list(row) for row in r["final_stm"]]


def test_two_body_agrees_with_kepler():
    x0 = np.array([7000e3, 1200e3, -300e3, -1.1e3, 7.2e3, 0.9e3])
    r = targetkit.propagate(x0, 5000.0, samples=10)
    assert r["x"].shape == (11, 6) and r["t"][0] == 0.0 and r["t"][-1] == 5000.0
    np.testing.assert_array_equal(r["x"][0], x0)
    np.testing.assert_array_equal(r["x"][-1], r["final_state"])
    for t, x in zip(r["t"], r["x"]):
        k = targetkit.kepler_propagate(GM_EARTH, x0, t)
        assert np.linalg.norm(x[:3] - k[:3]) < 1e-3  # [m], DOP853 at 1e-12 against closed form
        assert np.linalg.norm(x[3:] - k[3:]) < 1e-6  # [m/s]


def test_j2_stm_matches_central_differences():
    x0 = np.array([7000e3, 0.0, 100e3, 0.0, 6.5e3, 3.8e3])
    dt = 3000.0
    r = targetkit.propagate(x0, dt, j2=True, stm=True, samples=3)
    assert r["stm"].shape == (4, 6, 6)
    np.testing.assert_array_equal(r["stm"][0], np.eye(6))
    np.testing.assert_array_equal(r["stm"][-1], r["final_stm"])
    fd = np.zeros((6, 6))
    for j in range(6):
        h = 1.0 if j < 3 else 1e-3
        e = np.zeros(6)
        e[j] = h
        fd[:, j] = (targetkit.propagate(x0 + e, dt, j2=True)["final_state"]
                    - targetkit.propagate(x0 - e, dt, j2=True)["final_state"]) / (2 * h)
    scale = np.abs(r["final_stm"]).max(axis=0)
    assert np.max(np.abs(fd - r["final_stm"]) / scale) < 1e-6
    # J2 changes the answer (the two-body STM is not this one)
    plain = targetkit.propagate(x0, dt, stm=True)
    assert np.max(np.abs(plain["final_stm"] - r["final_stm"]) / scale) > 1e-4


def test_cr3bp_halo_closes_after_its_period_and_samples_are_dense_output():
    mu = targetkit.cr3bp_system("earth-moon")["mu"]
    o = targetkit.halo_orbit(mu, 2, "northern", "jacobi", 3.15)
    times = list(np.linspace(0.0, o["period"], 7))
    r = targetkit.propagate(o["x0"], o["period"], model="cr3bp", mu=mu, times=times)
    assert np.linalg.norm(r["final_state"] - o["x0"]) < 1e-8
    # a sample between steps (dense output) against a propagation that ends there
    end = targetkit.propagate(o["x0"], times[3], model="cr3bp", mu=mu)["final_state"]
    assert np.linalg.norm(r["x"][3] - end) < 1e-9


def test_bad_input_names_what_is_wrong():
    x0 = [7000e3, 0, 0, 0, 7.5e3, 0]
    with pytest.raises(targetkit.InputError, match="expected two_body, ephemeris or cr3bp"):
        targetkit.propagate(x0, 100.0, model="kepler")
    with pytest.raises(targetkit.InputError, match="exactly one of mu and system"):
        targetkit.propagate(x0, 1.0, model="cr3bp")
    with pytest.raises(targetkit.InputError, match="third bod"):
        targetkit.propagate(x0, 100.0, model="ephemeris", third_bodies=["earth"])
    with pytest.raises(targetkit.InputError, match="times"):
        targetkit.propagate(x0, 100.0, times=[0.0, 200.0])
    with pytest.raises(targetkit.InputError, match="samples or times"):
        targetkit.propagate(x0, 100.0, samples=2, times=[0.0, 50.0])
    with pytest.raises(targetkit.InputError, match="rel_tol"):
        targetkit.propagate(x0, 100.0, rel_tol=-1.0)
    with pytest.raises(targetkit.InputError):
        targetkit.propagate([7000e3, 0, 0, 0, math.nan, 0], 100.0)
