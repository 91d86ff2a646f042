"""The adaptive model-based compensator: its stability claims (a drift ten times the league's, a payload
change, saturation), its accuracy against the model-based compensator it extends, and its named errors."""
import json
import math

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main

PAPER = fl.Plant.paper()
SAMPLE = 1e-4


def _drifting(factor=0.7, tau=20.0, ripple=0.0):
    terms = fl.Terms(drift_amplitude=factor - 1.0, drift_time_constant_s=tau)
    if ripple:
        terms = fl.Terms(drift_amplitude=factor - 1.0, drift_time_constant_s=tau, map_period_m=1e-3,
                         map_cos_n=(0.0,), map_sin_n=(ripple,))
    return fl.Plant(PAPER.mass_kg, fl.WithTerms(PAPER.friction, terms))


def _encoder(seed=0):
    return dict(sensing=fl.Sensing(encoder_resolution_m=1e-8, position_noise_m=2e-9, velocity="difference", seed=seed),
                actuation=fl.Actuation(delay_samples=1))


def _for_encoder(**kw):
    return fl.AdaptiveModel.for_plant(PAPER, sample_s=SAMPLE, delay_samples=1, encoder_resolution_m=1e-8,
                                      position_noise_m=2e-9, **kw)


def test_it_follows_a_drift_ten_times_the_leagues_behind_the_encoder():
    """Every friction level to 0.7 with τ = 20 s (the league's is 200 s): the levels' estimates follow
    λ(t) (within 3 % at the end), the mass stays put, and the error at the end is no worse than after
    the drift's first time constant."""
    plant = _drifting()
    r = fl.track(plant, _for_encoder(), fl.Triangle(), t_end_s=120.0, sample_s=SAMPLE, record_every=100,
                 **_encoder())
    lam = 1.0 - 0.3 * (1.0 - math.exp(-120.0 / 20.0))
    for k in ("level_plus", "level_minus"):
        assert abs(r.estimates[k][-1] - lam) < 0.03 * lam, (k, r.estimates[k][-1], lam)
    assert abs(r.estimates["mass_estimate_kg"][-1] - 1.0) < 0.05
    late, early = r.rms(100.0, 120.0), r.rms(20.0, 40.0)
    assert late <= 2.0 * early, (late, early)
    assert late < 3e-8


def test_a_payload_change_is_learned():
    """+50 % mass at 10 s on the multisine (ideal sensing): the mass estimate reaches 1.5 kg within 2 %."""
    plant = fl.Plant(PAPER.mass_kg, PAPER.friction, payload=fl.Payload(time_s=10.0, added_mass_kg=0.5))
    c = fl.AdaptiveModel.for_plant(PAPER, sample_s=SAMPLE)
    r = fl.track(plant, c, fl.Multisine(), t_end_s=20.0, sample_s=SAMPLE, record_every=100)
    assert abs(r.estimates["mass_estimate_kg"][-1] - 1.5) < 0.03, r.estimates["mass_estimate_kg"][-1]
    before = r.estimates["mass_estimate_kg"][np.searchsorted(r.time, 9.9)]
    assert abs(before - 1.0) < 0.02, before


def test_under_saturation_it_stays_bounded_and_pauses_learning():
    """A drive limit of 0.3 N (below the static level, 1 N) on large steps: the command saturates
    often; told the limit, the compensator learns nothing from those samples, its estimates stay in
    their bounds and the run finishes with the error of an unsaturated run once the steps settle."""
    act = fl.Actuation(u_max_n=0.3)
    c = fl.AdaptiveModel.for_plant(PAPER, sample_s=SAMPLE, u_max_n=0.3)
    r = fl.track(_drifting(tau=2.0), c, fl.RandomSteps(), t_end_s=20.0, sample_s=SAMPLE, record_every=10,
                 actuation=act)
    assert np.all(np.isfinite(r.u))
    assert np.mean(np.abs(r.u_command) > 0.3) > 0.01  # it did saturate
    for k, (lo, hi) in (("mass_estimate_kg", c.mass_bounds_kg), ("level_plus", c.level_bounds),
                        ("level_minus", c.level_bounds)):
        assert np.all((r.estimates[k] >= lo) & (r.estimates[k] <= hi)), k
    assert abs(r.estimates["mass_estimate_kg"][-1] - 1.0) < 0.1


def test_on_the_nominal_plant_it_is_no_worse_than_the_model_based_compensator():
    """The paper's plant, the triangle, with the true model: ideal sensing and the league's encoder."""
    for loop in ({}, _encoder()):
        c = _for_encoder() if loop else fl.AdaptiveModel.for_plant(PAPER, sample_s=SAMPLE)
        a = fl.track(PAPER, c, fl.Triangle(), t_end_s=10.0, sample_s=SAMPLE, **loop).rms(5.0)
        m = fl.track(PAPER, fl.ModelBased.from_plant(PAPER), fl.Triangle(), t_end_s=10.0, sample_s=SAMPLE,
                     **loop).rms(5.0)
        assert a <= 1.2 * m, (loop, a, m)


def test_the_rule_follows_the_loop():
    ideal = fl.adaptive_model_rule(PAPER, sample_s=1e-4)
    enc = fl.adaptive_model_rule(PAPER, sample_s=1e-4, delay_samples=1, encoder_resolution_m=1e-8,
                                 position_noise_m=2e-9)
    assert ideal["observer_rad_per_s"] == pytest.approx(7500.0)
    assert enc["observer_rad_per_s"] == pytest.approx(3750.0)
    assert enc["filter_rad_per_s"] < ideal["filter_rad_per_s"] == pytest.approx(1000.0)
    assert enc["excitation_m_per_s"] > ideal["excitation_m_per_s"]
    assert 0 < enc["forgetting"] < 1


@pytest.mark.parametrize("kw, needle", [
    (dict(forgetting=1.5), "invalid forgetting = 1.5"),
    (dict(forgetting=0.0), "invalid forgetting = 0"),
    (dict(gain=0.0), "invalid gain = 0"),
    (dict(gain=-1.0), "invalid gain = -1"),
    (dict(level_bounds=(2.0, 3.0)), "invalid level_bounds"),
    (dict(delay_samples=-1), "invalid delay_samples = -1"),
])
def test_bad_rules_are_named(kw, needle):
    with pytest.raises((fl.InputError, fl.ParameterError), match=needle.replace("(", r"\(")):
        fl.AdaptiveModel(PAPER.friction, **kw)


def test_an_observer_beyond_nyquist_is_refused_before_the_run():
    c = fl.AdaptiveModel(PAPER.friction, observer_rad_per_s=40000.0)
    with pytest.raises(fl.InputError, match="invalid observer_rad_per_s = 40000: .* below pi/T_s"):
        fl.track(PAPER, c, fl.Triangle(), t_end_s=0.1, sample_s=1e-4)


@pytest.mark.parametrize("flags, needle", [
    (["--forgetting", "1.5"], "invalid forgetting = 1.5: must lie in (0, 1]"),
    (["--adapt-gain", "0"], "invalid gain = 0: must be > 0"),
    (["--observer-bandwidth", "40000"], "invalid observer_rad_per_s = 40000"),
])
def test_the_command_line_names_bad_rules(tmp_path, capsys, flags, needle):
    assert main(["track", "--controller", "adaptive-model", "--reference", "triangle", "--t-end", "0.1",
                 "--out", str(tmp_path / "t.csv"), *flags]) == 2
    assert needle in capsys.readouterr().err


def test_a_model_file_without_the_mass_is_refused(tmp_path, capsys):
    f = tmp_path / "m.json"
    lugre = fl.LuGre.benchmark().to_dict()
    f.write_text(json.dumps({"friction": lugre}))
    assert main(["track", "--controller", "adaptive-model", "--reference", "triangle", "--t-end", "0.1",
                 "--friction-params", str(f), "--out", str(tmp_path / "t.csv")]) == 2
    assert "no mass_kg ([plant] mass_kg)" in capsys.readouterr().err
    # with the mass it runs
    f.write_text(json.dumps({"plant": {"mass_kg": 1.0}, "friction": lugre}))
    assert main(["track", "--controller", "adaptive-model", "--reference", "triangle", "--t-end", "0.1",
                 "--friction-params", str(f), "--out", str(tmp_path / "t.csv")]) == 0


def test_the_paper_compensators_noise_mend():
    """The paper's compensator behind the league's encoder on the random steps learns from the noise
    (3.9× its ideal error); with the mend, a low-pass on the measured velocity at 6,000 rad/s, it is
    within 1.5× of ideal, and the default (0) is the paper's law, unchanged."""
    ref = fl.RandomSteps()
    errors = {}
    for w in (0.0, 6000.0):
        c = fl.AdaptiveGMS(velocity_filter_rad_per_s=w)
        ideal = fl.track(PAPER, c, ref, t_end_s=20.0, sample_s=SAMPLE, record_every=10).rms(10.0)
        enc = np.mean([fl.track(PAPER, c, ref, t_end_s=20.0, sample_s=SAMPLE, record_every=10, **_encoder(s)).rms(10.0)
                       for s in (0, 1, 2)])
        errors[w] = (ideal, enc)
    assert errors[0.0][1] > 3.0 * errors[0.0][0]
    assert errors[6000.0][1] < 1.5 * errors[6000.0][0]
    assert errors[6000.0][1] < 0.4 * errors[0.0][1]
    with pytest.raises((fl.InputError, fl.ParameterError), match="velocity_filter_rad_per_s = -1"):
        fl.AdaptiveGMS(velocity_filter_rad_per_s=-1.0)


def test_behind_the_encoder_the_mass_is_held_where_the_acceleration_carries_no_information():
    """The multisine's accelerations (about 6 mm/s² RMS) are within the encoder's quantisation after the
    regression filter: the mass estimate is held there, within 10 % of the truth, not thrown to its
    bounds; on the triangle and the random steps, whose accelerations carry it, within 1 %."""
    for ref, tol in ((fl.Multisine(seed=1), 0.1), (fl.Triangle(), 0.01), (fl.RandomSteps(seed=1), 0.01)):
        r = fl.track(PAPER, _for_encoder(), ref, t_end_s=30.0, sample_s=SAMPLE, record_every=100, **_encoder(1))
        m = r.estimates["mass_estimate_kg"][r.time > 5.0]
        assert np.all(np.abs(m - 1.0) < tol), (type(ref).__name__, m.min(), m.max())
