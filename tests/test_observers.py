"""The league's other compensators: the Friedland-Park observer and the model-based compensator with a
disturbance observer (their recorded forces reproduced by independent implementations of their
equations, sharing no code with the core, and what each is for), and the adaptive compensator
started from an identified model."""
import math

import numpy as np
import pytest

import frictionlab as fl
from conftest import independent_polynomial_fit
from frictionlab.cli import main


def _replay_friedland_park(r, kp, kd, m, k, band, a0, ts):
    """u_k = kp e + kd de + m a_ref + a_k s(v_k): a = z - k h(v), z' = (k/m) s(v) (u - a s(v)), forward Euler."""
    def s_h(v):
        if band > 0 and abs(v) < band:
            return v / band, 0.5 * v * v / band
        return (math.copysign(1.0, v) if v != 0 else 0.0), abs(v) - (0.5 * band if band > 0 else 0.0)

    out, z, a, u_prev = [], None, None, None
    for i in range(len(r.time)):
        v = r.v_measured[i]
        s, h = s_h(v)
        z = a0 + k * h if z is None else z + ts * (k / m) * s * (u_prev - a * s)
        a = z - k * h
        u = kp * (r.x_ref[i] - r.x_measured[i]) + kd * (r.v_ref[i] - v) + m * r.a_ref[i] + a * s
        out.append(u)
        u_prev = u
    return np.array(out)


@pytest.mark.parametrize("sensing", [None, fl.Sensing(encoder_resolution_m=1e-8, velocity="difference")])
def test_friedland_park_records_its_equations(sensing):
    plant = fl.Plant.paper()
    c = fl.FriedlandPark.for_plant(plant, rate_per_s=1000.0, smoothing_band_m_per_s=1e-5, initial_n=0.2)
    r = fl.track(plant, c, fl.Triangle(), t_end_s=2.0, sensing=sensing)
    u = _replay_friedland_park(r, 4e4, 200.0, plant.mass_kg, 1000.0 * plant.mass_kg, 1e-5, 0.2, 1e-4)
    err = np.abs(u - r.u_command)
    assert np.all(err <= 1e-12 * np.maximum(np.abs(u), np.abs(u).max() * 1e-3)), err.max()


def test_friedland_park_follows_a_drifting_level():
    # the level drops to 0.7 of itself: the estimate follows it, where a frozen curve does not
    plant = fl.Plant.paper()
    drifting = fl.Plant(plant.mass_kg, fl.WithTerms(plant.friction, fl.Terms(drift_amplitude=-0.3,
                                                                              drift_time_constant_s=2.0)))
    fp = fl.track(drifting, fl.FriedlandPark.for_plant(plant), fl.Triangle(), t_end_s=20.0, record_every=10)
    ff = fl.track(drifting, fl.FrictionFeedforward.from_plant(plant), fl.Triangle(), t_end_s=20.0, record_every=10)
    # measured: 2.5e-7 m against the frozen feed-forward's 4.1e-6 m over the last 5 s
    assert fp.rms(15.0) < 0.5 * ff.rms(15.0)


def _replay_model_based_dob(r, m, kappa, w):
    """The model-based law with a first-order observer of what the model misses: d = Q (u - F - m s v),
    fed u_{k-1} - F_{k-1}; F is the run's recorded model friction (the model's own integration is
    tested elsewhere)."""
    e_w = math.exp(-w * 1e-4)
    xi, res_prev, out = 0.0, 0.0, []
    for i in range(len(r.time)):
        v = r.v_measured[i]
        xi = e_w * xi + (1.0 - e_w) * (res_prev + m * w * v)
        d = xi - m * w * v
        e1 = r.x_ref[i] - r.x_measured[i]
        de1 = r.v_ref[i] - v
        e2 = de1 + kappa * e1
        res = m * (r.a_ref[i] + kappa * de1) + kappa * e2 + e1 + d
        out.append(res + r.terms["friction"][i])
        res_prev = res
    return np.array(out)


def test_model_based_dob_records_its_equations():
    plant = fl.Plant.paper()
    c = fl.ModelBased.from_plant(plant, dob_cutoff_rad_per_s=2500.0)
    r = fl.track(plant, c, fl.Triangle(), t_end_s=2.0, sensing=fl.Sensing(encoder_resolution_m=1e-8,
                                                                          velocity="difference"))
    assert set(r.terms) == {"feedforward", "feedback", "friction", "disturbance"}
    u = _replay_model_based_dob(r, plant.mass_kg, 200.0, 2500.0)
    err = np.abs(u - r.u_command)
    assert np.all(err <= 1e-12 * np.maximum(np.abs(u), np.abs(u).max() * 1e-3)), err.max()


def test_the_observer_takes_what_the_model_misses():
    # a force offset the model does not know (an inclined axis, a cable): the observer finds it
    plant = fl.Plant.paper()
    loaded = fl.Plant(plant.mass_kg, fl.WithTerms(plant.friction, fl.Terms(offset_n=0.3)))
    alone = fl.track(loaded, fl.ModelBased.from_plant(plant), fl.Triangle(), t_end_s=4.0)
    stack = fl.track(loaded, fl.ModelBased.from_plant(plant, dob_cutoff_rad_per_s=2500.0), fl.Triangle(), t_end_s=4.0)
    # measured: the model alone 7.5e-6 m (0.3 N against a 4e4 N/m loop), with the observer 7.6e-8 m
    assert stack.rms_second_half() < alone.rms_second_half() / 20
    assert abs(np.mean(stack.terms["disturbance"][stack.time > 2.0]) - 0.3) < 0.01
    # on the nominal plant with the true model, the observer's own error sets the floor: it reads
    # m s v from velocities held over the sample, which a changing acceleration breaks (measured:
    # 7.6e-8 m, against the model alone's 4.5e-11 m and the DOB on the PD's 1.0e-7 m)
    nominal = fl.track(plant, fl.ModelBased.from_plant(plant, dob_cutoff_rad_per_s=2500.0), fl.Triangle(), t_end_s=4.0)
    assert 1e-8 < nominal.rms_second_half() < 1.5e-7


def test_adaptive_from_an_identified_model():
    plant = fl.Plant(1.2, fl.GMS(stiffness_n_per_m=[2e4, 1e4, 5e3], alpha=[0.5, 0.3, 0.2], c_n_per_s=24.0,
                                 stribeck=fl.ExponentialStribeck.paper()))
    a = fl.AdaptiveGMS.from_plant(plant)
    assert a.blocks == 3 and a.initial_stiffness_n_per_m == (2e4, 1e4, 5e3)
    assert a.initial_mass_kg == 1.2
    # the least-squares polynomial of the plant's curve on the compensator's Ω, computed independently
    from frictionlab.identify.steady import PAPER_FIT_INTERVAL_M_PER_S, PAPER_FIT_SAMPLES
    beta = independent_polynomial_fit(fl.ExponentialStribeck.paper(), 4, PAPER_FIT_INTERVAL_M_PER_S,
                                      PAPER_FIT_SAMPLES)
    np.testing.assert_allclose(a.initial_beta, beta, rtol=1e-8)
    with pytest.raises(fl.InputError, match="starts from a GMS model, not lugre"):
        fl.AdaptiveGMS.from_plant(fl.Plant(1.0, fl.LuGre.benchmark()))


def test_the_new_compensators_from_the_command_line(tmp_path, capsys):
    out = str(tmp_path / "o.csv")
    for name, extra in (("friedland-park", ["--fp-rate", "800"]), ("model-based-dob", ["--dob-cutoff", "2000"]),
                        ("adaptive-identified", [])):
        assert main(["track", "--controller", name, *extra, "--reference", "triangle", "--t-end", "0.5",
                     "--out", out]) == 0, name
    capsys.readouterr()
    assert main(["track", "--controller", "friedland-park", "--fp-rate", "20000", "--reference", "triangle",
                 "--t-end", "0.1", "--out", out]) == 2
    assert "fp_gain_n_s_per_m = 20000" in capsys.readouterr().err
    assert main(["track", "--controller", "model-based-dob", "--dob-cutoff", "40000", "--reference", "triangle",
                 "--t-end", "0.1", "--out", out]) == 2
    assert "dob_cutoff_rad_per_s = 40000" in capsys.readouterr().err
