"""Identification from data: Stribeck fits, GMS identification with noise, the CLI, bad data."""
import json

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.identify import identify_gms, smooth_displacement

TRUE = fl.GMS([2e4, 8e3, 3e3], [0.5, 0.3, 0.2], 60.0, fl.ExponentialStribeck(0.5, 1.4, 2e-3, 1.3))


def make(x_fn, seed, T=2.0, fs=2000):
    rng = np.random.default_rng(seed)
    t = np.arange(int(T * fs) + 1) / fs
    x = x_fn(t)
    F = fl.simulate_motion(TRUE, t, x).friction
    return t, x + rng.normal(0, 2e-7, len(t)), F + rng.normal(0, 0.01 * np.ptp(F), len(t))


TRAIN = dict(x_fn=lambda t: 2e-3 * np.sin(2 * np.pi * 0.5 * t) + 2e-5 * np.sin(2 * np.pi * 3 * t), seed=1)
HELD = dict(x_fn=lambda t: 1.5e-3 * np.sin(2 * np.pi * 0.8 * t + 0.3) + 3e-5 * np.sin(2 * np.pi * 5 * t + 1), seed=2)


def test_stribeck_fits_recover_the_curve():
    s = fl.ExponentialStribeck(0.3, 0.9, 1.5e-3, 1.2)
    v = np.linspace(1e-5, 8e-3, 300)
    c, emax, erms = fl.fit_exponential_stribeck(v, s(v) + np.random.default_rng(0).normal(0, 1e-3, v.size))
    assert c.coulomb_n == pytest.approx(0.3, rel=0.02) and c.static_n == pytest.approx(0.9, rel=0.02)
    assert c.stribeck_velocity_m_per_s == pytest.approx(1.5e-3, rel=0.05) and erms < 2e-3
    beta, _, rms4 = fl.fit_polynomial_stribeck(v, s(v), 4)
    _, _, rms8 = fl.fit_polynomial_stribeck(v, s(v), 8)
    assert len(beta) == 4 and rms8 < rms4


def test_identified_model_predicts_held_out_motion():
    """Synthetic, noisy data from parameters unlike the paper's (measured on the full 4 s / 5 kHz
    case: 1.0% held-out NRMS; here a shorter, faster case)."""
    t, x, F = make(**TRAIN)
    held = make(**HELD)
    r = identify_gms(t, x, F, blocks=3, method="pso", seed=0, heldout=held, iterations=40, swarm=32)
    assert r.heldout_normalised_rms_error <= 0.03, r
    assert r.normalised_rms_error <= 0.03
    # a prediction, not the parameters: this short swarm predicts within 3% with a curve unlike TRUE's
    # (measured: F_C 0.40 against 0.5 N, shape 0.66 against 1.3); the least squares below recovers them


def test_least_squares_is_the_default_and_predicts_as_well_as_the_swarm():
    """The default method: least squares from the data's guess. On the documented 4 s / 5 kHz cases
    (benchmarks/identify_synthetic.py) 6.9x and 7.3x faster than PSO in the same run, at 1.090x and
    1.005x PSO's held-out error; here, on the short case, within 1.1x of the swarm above."""
    t, x, F = make(**TRAIN)
    held = make(**HELD)
    lsq = identify_gms(t, x, F, blocks=3, seed=0, heldout=held)
    pso = identify_gms(t, x, F, blocks=3, method="pso", seed=0, heldout=held, iterations=40, swarm=32)
    assert lsq.method == "lsq"
    assert lsq.heldout_normalised_rms_error <= 1.1 * pso.heldout_normalised_rms_error, (lsq, pso)
    # and it finds the parameters the data came from (measured: the curve's four within 1.4%, C within
    # 0.5%, the presliding stiffness sum(alpha k) within 3.3%; the blocks' k and alpha trade off against
    # each other, k_2 by 9.5%, so they are held to 15% and 0.05)
    m, s = lsq.model, lsq.model.stribeck
    true = TRUE.stribeck
    assert s.coulomb_n == pytest.approx(true.coulomb_n, rel=0.03) and s.static_n == pytest.approx(true.static_n, rel=0.03)
    assert s.stribeck_velocity_m_per_s == pytest.approx(true.stribeck_velocity_m_per_s, rel=0.05)
    assert s.shape == pytest.approx(true.shape, rel=0.05) and m.c_n_per_s == pytest.approx(TRUE.c_n_per_s, rel=0.05)
    stiffness = lambda g: float(np.dot(g.stiffness_n_per_m, g.alpha))  # noqa: E731
    assert stiffness(m) == pytest.approx(stiffness(TRUE), rel=0.06)
    np.testing.assert_allclose(m.stiffness_n_per_m, TRUE.stiffness_n_per_m, rtol=0.15)
    np.testing.assert_allclose(m.alpha, TRUE.alpha, atol=0.05)
    assert lsq.evaluations < pso.evaluations / 5
    with pytest.raises(fl.InputError, match="'lsq', 'pso' or 'nelder-mead'"):
        identify_gms(t, x, F, blocks=3, method="anneal")


def test_nelder_mead_and_reproducibility():
    t, x, F = make(**TRAIN)
    a = identify_gms(t, x, F, blocks=2, method="nelder-mead", seed=3)
    b = identify_gms(t, x, F, blocks=2, method="nelder-mead", seed=3)
    assert a.model == b.model and a.normalised_rms_error <= 0.05
    # two blocks for three: the friction levels still come out (measured: F_C 4.1%, F_S 4.1% off)
    assert a.model.stribeck.coulomb_n == pytest.approx(TRUE.stribeck.coulomb_n, rel=0.06)
    assert a.model.stribeck.static_n == pytest.approx(TRUE.stribeck.static_n, rel=0.06)


def test_smoothing_keeps_the_signal():
    t = np.linspace(0, 1, 2001)
    x = 1e-3 * np.sin(2 * np.pi * t)
    np.testing.assert_allclose(smooth_displacement(t, x, 0.01), x, atol=1e-8)
    tn = np.sort(np.random.default_rng(0).uniform(0, 1, 2001))
    np.testing.assert_allclose(smooth_displacement(tn, 1e-3 * np.sin(2 * np.pi * tn), 0.01), 1e-3 * np.sin(2 * np.pi * tn), atol=5e-7)


def test_cli_writes_params_that_simulate_accepts(tmp_path):
    t, x, F = make(**TRAIN)
    data = tmp_path / "data.csv"
    data.write_text("t,x,friction\n" + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in zip(t.tolist(), x.tolist(), F.tolist())))
    out = tmp_path / "params.json"
    assert main(["identify", "--data", str(data), "--blocks", "2", "--out", str(out), "--method", "nelder-mead"]) == 0
    p = json.loads(out.read_text())
    assert len(p["k"]) == 2 and len(p["alpha"]) == 2 and abs(sum(p["alpha"]) - 1) < 1e-12
    assert set(p["stribeck"]) == {"F_C", "F_S", "V_S", "sigma_S"} and p["rms_error"] > 0
    force = tmp_path / "f.csv"
    force.write_text("t,u\n0,1.0\n0.05,0\n")
    assert main(["simulate", "--force", str(force), "--out", str(tmp_path / "o.csv"), "--params", str(out)]) == 0


@pytest.mark.parametrize("mutate, needle", [
    (lambda t, x, f: (t, x, np.where(np.arange(len(f)) == 5, np.nan, f)), "friction[5]"),
    (lambda t, x, f: (t[:20], x[:20], f[:20]), "at least 50"),
    (lambda t, x, f: (t, np.zeros_like(x), f), "column x is constant"),
    (lambda t, x, f: (np.where(np.arange(len(t)) == 9, t[8], t), x, f), "t[9]"),
])
def test_bad_data(mutate, needle):
    t, x, F = make(**TRAIN)
    with pytest.raises(fl.InputError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        identify_gms(*mutate(t, x, F), blocks=2)
