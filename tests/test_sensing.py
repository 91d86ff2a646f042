"""The loop a drive runs: sensing and actuation between plant and controller (issue: a real loop)."""
import numpy as np
import pytest

import frictionlab as fl

PLANT = fl.Plant.paper()


def test_ideal_sensing_and_actuation_change_nothing():
    base = fl.track(PLANT, fl.PID.paper_pid(), fl.Triangle(), t_end_s=0.4)
    ideal = fl.track(PLANT, fl.PID.paper_pid(), fl.Triangle(), t_end_s=0.4, sensing=fl.Sensing(),
                     actuation=fl.Actuation())
    for k in ("x", "v", "u", "friction"):
        np.testing.assert_array_equal(getattr(base, k), getattr(ideal, k))
    np.testing.assert_array_equal(ideal.x_measured, ideal.x)
    np.testing.assert_array_equal(ideal.u_command, ideal.u)


def test_the_controller_sees_the_encoder_and_the_plant_feels_the_actuator():
    q = 1e-8
    r = fl.track(PLANT, fl.PID.paper_pd(), fl.Triangle(), t_end_s=0.3,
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
    run = lambda seed: fl.track(PLANT, fl.PID.paper_pd(), fl.Step(1e-4), t_end_s=0.05,  # noqa: E731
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
    header = rows[0].split(",")
    assert [c for c in header if not c.startswith("plant_")][-3:] == ["x_measured", "v_measured", "u_command"]
    assert len(rows) == 1 + 51


@pytest.mark.parametrize("name, reference, t_end, loop", [
    # each blew up with the uncapped robust gain: at 0.492 s, and at 401.3 s
    ("1 nm encoder, differenced velocity, one sample of delay", fl.Multisine(), 5.0,
     dict(sensing=fl.Sensing(encoder_resolution_m=1e-9, velocity="difference"), actuation=fl.Actuation(delay_samples=1))),
    ("ideal, long", fl.Multisine(), 450.0, {}),
])
def test_the_adaptive_compensator_stays_within_the_sampled_loops_slope_limit(name, reference, t_end, loop):
    import dataclasses

    # the paper's uncapped law, without the known set either (projected, the loop still chatters at
    # the sample rate, |u| ~ 2e3 N with Δ̂ at its bound, but stays finite)
    inf = float("inf")
    uncapped = dataclasses.replace(fl.AdaptiveGMS.paper(), robust_slope_ratio=inf, mass_range_kg=(1e-6, inf),
                                   delta_max_n=inf, stiffness_max_n_per_m=inf, slip_force_max_n=inf)
    with pytest.raises(fl.SimulationError, match="blew up"):
        fl.track(PLANT, uncapped, reference, t_end_s=t_end, record_every=1000, **loop)
    r = fl.track(PLANT, fl.AdaptiveGMS.paper(), reference, t_end_s=t_end, record_every=100, **loop)
    m, delta = r.estimates["m"], r.estimates["delta"]
    # the slope κ(1 + m̂) + Δ̂ η_Δ g never exceeds 0.5 m̂/T_s: the run stays bounded
    assert np.all(np.abs(r.error) < 1e-5), name
    assert 0.5 < m.min() and m.max() < 1.5 and delta.max() < 1e-2, (m.min(), m.max(), delta.max())


def test_projection_onto_the_known_set_keeps_a_noisy_loop_bounded():
    """With a 10 nm encoder and 100 nm of position noise the mass law's gradient is biased (κ times the
    squared velocity noise) and the unexcited directions of θ̂ walk: without the known set the
    estimates run away and the loop blows up at 29.6 s; projected, m̂ stops at its bound and the run
    finishes (docs/paper-notes.md, "Long-run stability")."""
    import dataclasses

    loop = dict(sensing=fl.Sensing(encoder_resolution_m=1e-8, position_noise_m=1e-7, velocity="difference", seed=1),
                actuation=fl.Actuation(delay_samples=1))
    inf = float("inf")
    ctrl = fl.AdaptiveGMS.paper()
    free = dataclasses.replace(ctrl, mass_range_kg=(1e-6, inf), delta_max_n=inf, stiffness_max_n_per_m=inf,
                               slip_force_max_n=inf)
    with pytest.raises(fl.SimulationError, match="blew up"):
        fl.track(PLANT, free, fl.Multisine(seed=1), t_end_s=40.0, record_every=1000, **loop)
    r = fl.track(PLANT, ctrl, fl.Multisine(seed=1), t_end_s=40.0, record_every=100, **loop)
    e = r.estimates
    assert ctrl.mass_range_kg[0] <= e["m"].min() and e["m"].max() <= ctrl.mass_range_kg[1]
    assert e["delta"].max() <= ctrl.delta_max_n
    assert np.all(np.abs(r.error) < 1e-5)


def test_estimates_outside_the_known_set_are_refused_by_name():
    ctrl = fl.AdaptiveGMS.paper()
    good = {"mass_kg": 1.0, "delta_n": 0.0, "stiffness_n_per_m": [1e4] * 4, "theta_slip": [[0.1, 0, 0, 0]] * 4}
    fl.AdaptiveGMS(estimates=good)
    for key, value, field in [("mass_kg", 3.0, "mass_kg"), ("delta_n", 2.0, "delta_n"),
                              ("stiffness_n_per_m", [1e4, 1e4, 1e6, 1e4], "stiffness_n_per_m"),
                              ("theta_slip", [[0.1, 0, 0, 0]] * 3 + [[5.0, 0, 0, 0]], "theta_slip")]:
        with pytest.raises(fl.InputError, match=field):
            fl.AdaptiveGMS(estimates={**good, key: value})
    for kw, field in [(dict(mass_range_kg=(0.0, 2.0)), "mass_range_kg.lo"),
                      (dict(mass_range_kg=(1.5, 2.0)), "initial_mass_kg"),
                      (dict(delta_max_n=float("nan")), "delta_max_n"),
                      (dict(slip_force_max_n=-1.0), "slip_force_max_n"),
                      (dict(slip_force_max_n=0.01), "initial_beta")]:
        with pytest.raises(fl.ParameterError, match=field):
            fl.AdaptiveGMS(**kw)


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
            fl.track(PLANT, fl.AdaptiveGMS.paper(), fl.Step(), t_end_s=1.0, sample_s=0.01)


def test_a_stable_loop_warns_of_nothing():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", fl.StabilityWarning)
        for c in (fl.PID.paper_pd(), fl.PID.paper_pid(), fl.AdaptiveGMS.paper(), fl.Oracle()):
            fl.track(PLANT, c, fl.Step(), t_end_s=0.01, actuation=fl.Actuation(delay_samples=1))


def test_the_adaptive_laws_pause_while_the_drive_saturates():
    """The default multisine needs more than 0.7 N: adapting through the clipped commands winds Δ̂ up
    (0.105 N after 10 s) and spoils the triangle; told the limit, the laws pause there."""
    act = fl.Actuation(u_max_n=0.7)
    with pytest.warns(fl.SaturationWarning, match="u_max_n=0.7"):
        blind, _ = fl.adapt_first(PLANT, fl.AdaptiveGMS.paper(), 10.0, actuation=act)
    told, run = fl.adapt_first(PLANT, fl.AdaptiveGMS(u_max_n=0.7), 10.0, actuation=act)
    assert np.mean(np.abs(run.u_command) > 0.7) > 0.01  # it did saturate
    assert blind.estimates["delta_n"] > 0.05 > 0.01 > told.estimates["delta_n"]
    with pytest.warns(fl.SaturationWarning):
        rms_blind = fl.track(PLANT, blind, fl.Triangle(), t_end_s=4.0, actuation=act).rms_second_half()
    rms_told = fl.track(PLANT, told, fl.Triangle(), t_end_s=4.0, actuation=act).rms_second_half()
    assert rms_told < 1e-7 < 3e-7 < rms_blind, (rms_told, rms_blind)
    with pytest.raises(fl.ParameterError, match="u_max_n"):
        fl.AdaptiveGMS(u_max_n=0.0)


def test_the_track_command_tells_the_adaptive_compensator_the_drive_limit(tmp_path, capsys):
    from frictionlab.cli import main

    out = tmp_path / "o.csv"
    assert main(["track", "--controller", "adaptive", "--reference", "triangle", "--t-end", "0.2", "--u-max", "0.7",
                 "--out", str(out)]) == 0
    assert "warning" not in capsys.readouterr().err
    # the same run in Python, the compensator not told: the warning the CLI avoids
    with pytest.warns(fl.SaturationWarning):
        fl.track(PLANT, fl.AdaptiveGMS.paper(), fl.Triangle(), t_end_s=0.2, actuation=fl.Actuation(u_max_n=0.7))
