"""Friction feed-forward from the plant's own static curve: the recorded forces of a run reproduced by an
independent implementation of the law (Python, sharing no code with the core), every model's steady
curve, and its bad inputs."""
import math

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main


def _curve(c, speed):
    """The exponential Stribeck curve, F_C + (F_S - F_C) exp(-(|v|/V_S)^shape), written out here."""
    return c.coulomb_n + (c.static_n - c.coulomb_n) * np.exp(-(speed / c.stribeck_velocity_m_per_s) ** c.shape)


def _replay(r, kp, kd, m, curve, viscous, band):
    v = np.asarray(r.v_ref)
    sign = np.clip(v / band, -1.0, 1.0) if band > 0 else np.sign(v)
    friction = _curve(curve, np.abs(v)) * sign + viscous * v
    return (kp * (r.x_ref - r.x_measured) + kd * (r.v_ref - r.v_measured) + m * np.asarray(r.a_ref) + friction,
            friction)


@pytest.mark.parametrize("band", [1e-5, 0.0])
def test_the_recorded_forces_are_the_law(band):
    plant = fl.Plant.paper()
    ff = fl.FrictionFeedforward.from_plant(plant, smoothing_band_m_per_s=band)
    assert ff.stribeck == plant.friction.stribeck and ff.ff_mass_kg == plant.mass_kg
    r = fl.track(plant, ff, fl.Triangle(), t_end_s=4.0)
    u, friction = _replay(r, 4e4, 200.0, plant.mass_kg, plant.friction.stribeck, 0.0, band)
    err = np.abs(u - r.u_command)
    assert np.all(err <= 1e-12 * np.maximum(np.abs(u), np.abs(u).max() * 1e-3)), err.max()
    assert np.allclose(r.terms["friction"], friction, rtol=1e-13, atol=1e-15)


def test_the_feedforward_beats_pd_and_loses_to_the_dynamic_model():
    plant = fl.Plant.paper()
    pd = fl.track(plant, fl.PID.paper_pd(), fl.Triangle(), t_end_s=4.0).rms_second_half()
    ff = fl.track(plant, fl.FrictionFeedforward.from_plant(plant), fl.Triangle(), t_end_s=4.0).rms_second_half()
    mb = fl.track(plant, fl.ModelBased.from_plant(plant), fl.Triangle(), t_end_s=4.0).rms_second_half()
    # measured: PD 8.48e-6 m, feed-forward 3.29e-6 m, model-based 4.5e-11 m (second half): the static
    # curve puts F_S = 1.05 N in at each reversal, where GMS's blocks are still in presliding
    assert mb < ff < pd / 2


def test_every_models_steady_curve():
    curve = fl.ExponentialStribeck(1.0, 1.5, 1e-3, 2.0)
    assert fl.LuGre(sigma0_n_per_m=1e5, sigma1_n_s_per_m=300.0, viscous_n_s_per_m=0.4,
                    stribeck=curve).steady_curve() == (curve, 0.4)
    c, s2 = fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=2.0, viscous_n_s_per_m=0.1).steady_curve()
    assert (c.coulomb_n, c.static_n, s2) == (2.0, 2.0, 0.1)
    c, _ = fl.MaxwellSlip(stiffness_n_per_m=[1e4, 5e3], thresholds_n=[0.2, 0.3]).steady_curve()
    assert math.isclose(c.coulomb_n, 0.5) and c.static_n == c.coulomb_n
    w = fl.WithTerms(fl.GMS.paper(), fl.Terms(offset_n=1.0))
    assert w.steady_curve() == (fl.GMS.paper().stribeck, 0.0)


def test_bad_inputs_are_named(tmp_path, capsys):
    with pytest.raises(fl.ParameterError, match="smoothing_band_m_per_s"):
        fl.FrictionFeedforward.from_plant(fl.Plant.paper(), smoothing_band_m_per_s=-1.0)
    with pytest.raises(fl.ParameterError, match="ff_mass_kg"):
        fl.FrictionFeedforward(kp=1.0, kd=1.0, ff_mass_kg=-2.0, stribeck=fl.ExponentialStribeck.paper())
    out = str(tmp_path / "o.csv")
    assert main(["track", "--controller", "feedforward", "--reference", "triangle", "--t-end", "0.5",
                 "--out", out]) == 0
    assert "second half" in capsys.readouterr().out
    assert main(["track", "--controller", "pd", "--ff-band", "1e-4", "--reference", "triangle", "--t-end", "0.1",
                 "--out", out]) == 2
    assert "only the feedforward and friedland-park controllers use it" in capsys.readouterr().err
