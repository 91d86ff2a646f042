"""The loop a drive runs: sensing and actuation between plant and controller (issue: a real loop)."""
import numpy as np
import pytest

import frictionlab as fl

PLANT = fl.Plant.paper()


def test_ideal_sensing_and_actuation_change_nothing():
    base = fl.track(PLANT, fl.PID.paper_pid(), fl.Triangle(), t_end=0.4)
    ideal = fl.track(PLANT, fl.PID.paper_pid(), fl.Triangle(), t_end=0.4, sensing=fl.Sensing(),
                     actuation=fl.Actuation())
    for k in ("x", "v", "u", "friction"):
        np.testing.assert_array_equal(getattr(base, k), getattr(ideal, k))
    np.testing.assert_array_equal(ideal.x_measured, ideal.x)
    np.testing.assert_array_equal(ideal.u_command, ideal.u)


def test_the_controller_sees_the_encoder_and_the_plant_feels_the_actuator():
    q = 1e-8
    r = fl.track(PLANT, fl.PID.paper_pd(), fl.Triangle(), t_end=0.3,
                 sensing=fl.Sensing(encoder_resolution_m=q, velocity="difference"),
                 actuation=fl.Actuation(delay_samples=2, u_max_n=0.3, force_resolution_n=1e-3))
    # measured positions are whole counts, within half a count of the truth
    counts = r.x_measured / q
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-6)
    assert np.max(np.abs(r.x_measured - r.x)) <= 0.5 * q * (1 + 1e-9)
    # the velocity is the backward difference of those positions
    np.testing.assert_allclose(r.v_measured[1:], np.diff(r.x_measured) / 1e-4, rtol=0, atol=1e-12)
    # the applied force is the command two samples late, quantised to 1 mN and saturated at 0.3 N
    # (round half away from zero, as the core rounds)
    c = r.u_command / 1e-3
    want = np.clip(np.sign(c) * np.floor(np.abs(c) + 0.5) * 1e-3, -0.3, 0.3)
    np.testing.assert_allclose(r.u[2:], want[:-2], rtol=0, atol=1e-15)
    assert np.all(r.u[:2] == 0.0) and np.max(np.abs(r.u)) == 0.3 and np.max(np.abs(r.u_command)) > 0.3


def test_noise_is_seeded():
    run = lambda seed: fl.track(PLANT, fl.PID.paper_pd(), fl.Step(1e-4), t_end=0.05,  # noqa: E731
                                sensing=fl.Sensing(position_noise_m=2e-9, seed=seed))
    a, b, c = run(1), run(1), run(2)
    np.testing.assert_array_equal(a.x_measured, b.x_measured)
    assert not np.array_equal(a.x_measured, c.x_measured)
    assert 1.5e-9 < np.std(a.x_measured - a.x) < 2.5e-9


@pytest.mark.parametrize("make, needle", [
    (lambda: fl.Sensing(encoder_resolution_m=-1e-9), "encoder_resolution_m"),
    (lambda: fl.Sensing(encoder_resolution_m=float("nan")), "encoder_resolution_m"),
    (lambda: fl.Sensing(position_noise_m=float("inf")), "position_noise_m"),
    (lambda: fl.Sensing(velocity="guess"), "velocity"),
    (lambda: fl.Sensing(velocity="filtered", velocity_cutoff_hz=0.0), "velocity_cutoff_hz"),
    (lambda: fl.Actuation(delay_samples=-1), "delay_samples"),
    (lambda: fl.Actuation(delay_samples=1.5), "delay_samples"),
    (lambda: fl.Actuation(u_max_n=0.0), "u_max_n"),
    (lambda: fl.Actuation(u_max_n=float("nan")), "u_max_n"),
    (lambda: fl.Actuation(force_resolution_n=-1.0), "force_resolution_n"),
])
def test_bad_sensing_and_actuation_are_named(make, needle):
    with pytest.raises(fl.InputError, match=needle):
        make()


@pytest.mark.parametrize("flag, value", [("--encoder-resolution", "-1e-9"), ("--encoder-resolution", "nan"),
                                         ("--position-noise", "0"), ("--u-max", "-2"), ("--delay-samples", "-1"),
                                         ("--delay-samples", "1.5"), ("--record-every", "0")])
def test_bad_loop_options_exit_2_naming_the_option(flag, value, tmp_path, capsys):
    from frictionlab.cli import main

    with pytest.raises(SystemExit) as e:
        main(["track", "--controller", "pd", "--reference", "step", "--t-end", "0.01", flag, value,
              "--out", str(tmp_path / "o.csv")])
    assert e.value.code == 2
    assert flag.lstrip("-") in capsys.readouterr().err


def test_track_cli_takes_the_loop_options(tmp_path):
    from frictionlab.cli import main

    out = tmp_path / "o.csv"
    assert main(["track", "--controller", "pid", "--reference", "step", "--t-end", "0.05", "--encoder-resolution",
                 "1e-8", "--velocity", "filtered", "--delay-samples", "1", "--u-max", "3", "--record-every", "10",
                 "--out", str(out)]) == 0
    rows = out.read_text().splitlines()
    assert rows[0].split(",")[-3:] == ["x_measured", "v_measured", "u_command"]
    assert len(rows) == 1 + 51


@pytest.mark.parametrize("name, reference, t_end, loop", [
    # each blew up with the uncapped robust gain: at 0.492 s, and at 401.3 s
    ("1 nm encoder, differenced velocity, one sample of delay", fl.Multisine(), 5.0,
     dict(sensing=fl.Sensing(encoder_resolution_m=1e-9, velocity="difference"), actuation=fl.Actuation(delay_samples=1))),
    ("ideal, long", fl.Multisine(), 450.0, {}),
])
def test_the_adaptive_compensator_stays_within_the_sampled_loops_slope_limit(name, reference, t_end, loop):
    import dataclasses

    uncapped = dataclasses.replace(fl.AdaptiveGMS.paper(), robust_slope_ratio=float("inf"))
    with pytest.raises(fl.SimulationError, match="non-finite"):
        fl.track(PLANT, uncapped, reference, t_end=t_end, record_every=1000, **loop)
    r = fl.track(PLANT, fl.AdaptiveGMS.paper(), reference, t_end=t_end, record_every=100, **loop)
    m, delta = r.estimates["m"], r.estimates["delta"]
    # the slope κ(1 + m̂) + Δ̂ η_Δ g never exceeds 0.5 m̂/T_s: the run stays bounded
    assert np.all(np.abs(r.error) < 1e-5), name
    assert 0.5 < m.min() and m.max() < 1.5 and delta.max() < 1e-2, (m.min(), m.max(), delta.max())


@pytest.mark.parametrize("delay, limit", [(0, 2.0), (1, 1.0), (2, 2 * np.sin(np.pi / 10))])
def test_the_sampled_loop_check_has_the_velocity_feedback_limit_of_the_derivation(delay, limit):
    """A velocity feedback K on a unit mass sampled every T_s with d samples of delay is stable only
    while K T_s < 2 sin(π/(2(2d+1))) (docs/paper-notes.md, "Long-run stability")."""
    from frictionlab.control import sampled_loop_poles

    ts = 1e-4

    def rho(c):
        z = sampled_loop_poles(1.0, 0.0, c / ts, 0.0, ts, delay)
        # the position's own pole at z = 1, which a velocity feedback leaves where it is, set aside
        return float(np.max(np.abs(z[np.abs(z - 1.0) > 1e-9])))

    assert rho(0.98 * limit) < 1.0 < rho(1.02 * limit)


def test_an_unstable_sampled_loop_is_named_before_and_when_it_blows_up():
    with pytest.warns(fl.StabilityWarning, match="kp = 40001.*0.01 s"):
        with pytest.raises(fl.SimulationError, match="blew up.*the sampled linear loop is unstable: kp = 40001"):
            fl.track(PLANT, fl.AdaptiveGMS.paper(), fl.Step(), t_end=1.0, sample_s=0.01)


def test_a_stable_loop_warns_of_nothing():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", fl.StabilityWarning)
        for c in (fl.PID.paper_pd(), fl.PID.paper_pid(), fl.AdaptiveGMS.paper(), fl.Oracle()):
            fl.track(PLANT, c, fl.Step(), t_end=0.01, actuation=fl.Actuation(delay_samples=1))
