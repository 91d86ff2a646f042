"""Closed-loop acceptance properties of issue 'controllers', on short runs."""
import re

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main

PLANT = fl.Plant.paper()


@pytest.fixture(scope="module")
def triangle():
    return {name: fl.track(PLANT, c, fl.Triangle(), t_end_s=3.0).rms_second_half()
            for name, c in [("pd", fl.PID.paper_pd()), ("pid", fl.PID.paper_pid()), ("oracle", fl.Oracle())]}


@pytest.fixture(scope="module")
def adapted(paper_adaptation):
    return paper_adaptation


def test_triangle_ordering(triangle):
    assert triangle["oracle"] <= triangle["pid"] / 10
    assert triangle["pid"] < triangle["pd"]


def test_adaptive_after_convergence_beats_pid_fivefold_on_the_triangle(triangle, adapted):
    ctrl, _ = adapted
    rms = fl.track(PLANT, ctrl, fl.Triangle(), t_end_s=3.0).rms_second_half()
    assert rms * 5 <= triangle["pid"], (rms, triangle["pid"])


def test_multisine_error_falls_as_it_learns_and_lyapunov_never_exceeds_its_start(adapted):
    _, run = adapted
    t1 = run.time[-1]
    # learning lowers the error: the last quarter's RMS at most three quarters of the first's (the claim),
    # measured 7.29e-8 -> 4.32e-8 m, a ratio of 0.593, with the robust slope capped at the sampled
    # loop's limit (the uncapped law, which runs away within minutes, halved it)
    ratio = run.rms(0.75 * t1) / run.rms(0.0, 0.25 * t1)
    assert ratio < 0.75, ratio
    # and, as a regression value, that 0.593: the run is deterministic on one machine, and 5% is what
    # another libm's last bits, amplified over 60 s of learning, are allowed to move it (not measured:
    # CI runs on the same image); a change of the law's numbers moves it by more
    assert ratio == pytest.approx(0.593, rel=0.05), ratio
    # eq. (32)'s V along the run: its largest value is its first (measured: V_max = V_0, V_end = 0.974 V_0)
    V = run.estimates["V"]
    assert np.all(np.isfinite(V)) and V.max() <= V[0] * (1 + 1e-12) and V[-1] < 0.99 * V[0]
    assert run.delta_bound_n > 0


def test_steady_state_error_after_steps(adapted):
    ctrl, _ = adapted
    runs = {n: fl.track(PLANT, c, fl.Step(1e-4), t_end_s=2.0)
            for n, c in [("pd", fl.PID.paper_pd()), ("pid", fl.PID.paper_pid()), ("adaptive", ctrl)]}

    def mean_abs(r, a, b):
        m = (r.time > a) & (r.time <= b)
        return np.abs(r.error[m]).mean()

    pd_early, pd_late = mean_abs(runs["pd"], 0.5, 0.75), mean_abs(runs["pd"], 1.75, 2.0)
    assert pd_late > 1e-6, "PD keeps a steady-state error (friction / k_P)"
    assert pd_late == pytest.approx(pd_early, rel=0.01), "and it does not decay"
    early, late = mean_abs(runs["pid"], 0.5, 0.75), mean_abs(runs["pid"], 1.75, 2.0)
    assert late < pd_late / 20 and late < early, "PID drives the error towards zero"
    # the adaptive compensator holds a residual error a twentieth of PD's: at rest its robust term is a
    # stiffness κ·Δ̂η_Δg on e₁ whose g is capped by the sampled loop's slope limit, so the error no
    # longer creeps down as g(t) grows (measured: 3.40e-7 m, flat; uncapped 1.95e-7 -> 1.69e-7 m)
    early, late = mean_abs(runs["adaptive"], 0.5, 0.75), mean_abs(runs["adaptive"], 1.75, 2.0)
    assert late < pd_late / 20 and late <= early * (1 + 1e-3), "the adaptive compensator holds its error"


def test_estimator_states_follow_the_estimated_model():
    """Replay the estimator's switching in plain Python on the recorded motion: it matches the
    recorded χ̂, and differs from the plant's true block states."""
    k0 = (4e4, 3e4, 2e4, 1e4)  # far from the plant's k, and frozen
    c = fl.AdaptiveGMS(gamma_slip=1e-30, gamma_stick=1e-30, gamma_m=1e-30, gamma_delta=1e-30,
                       initial_stiffness_n_per_m=k0)
    r = fl.track(PLANT, c, fl.Triangle(speed_m_per_s=1e-3, half_period_s=0.2), t_end_s=0.8)
    beta = np.array([0.3, 0, 0, 0]) / 4
    lo, hi = c.speed_interval_m_per_s
    defl, slip, f_prev = np.zeros(4), np.zeros(4, int), np.zeros(4)
    x_prev = r.x[0]
    predicted = np.zeros((4, len(r.time)), bool)
    for n, (x, v) in enumerate(zip(r.x, r.v)):
        w = min(max(abs(v), lo), hi)
        thr = beta @ w ** np.arange(4)
        for i in range(4):
            if slip[i] != 0 and slip[i] * v <= 0:
                slip[i], defl[i] = 0, f_prev[i] / k0[i]
            elif slip[i] == 0:
                defl[i] += x - x_prev
            if slip[i] == 0 and v != 0 and k0[i] * defl[i] * np.sign(v) > thr:
                slip[i] = 1 if v > 0 else -1
            f_prev[i] = k0[i] * defl[i] if slip[i] == 0 else slip[i] * thr
            predicted[i, n] = slip[i] == 0
        x_prev = x
    recorded = np.array([r.estimates[f"est_stick_{i}"] for i in range(1, 5)]).astype(bool)
    np.testing.assert_array_equal(recorded, predicted)
    assert (recorded != r.plant_sticking).mean() > 0.01, "the estimator's states are not the plant's"


@pytest.mark.parametrize("kw, needle", [
    (dict(eta_delta=1.0), "eta_delta"), (dict(kappa=float("nan")), "kappa"), (dict(gamma_m=-1.0), "gamma_m"),
    (dict(order=0, initial_beta=()), "order"), (dict(blocks=0, initial_stiffness_n_per_m=()), "blocks"),
    (dict(speed_interval_m_per_s=(2e-3, 1e-3)), "speed_interval_m_per_s.hi"),
    (dict(sigma_delta=-0.1), "sigma_delta"), (dict(initial_mass_kg=0.0), "initial_mass_kg"),
    (dict(stick_regressor="spring"), "stick_regressor"),
])
def test_bad_gains_are_named(kw, needle):
    with pytest.raises(ValueError, match=needle):
        fl.track(PLANT, fl.AdaptiveGMS(**kw), fl.Step(), t_end_s=0.01)


@pytest.mark.parametrize("make, error, needle", [
    (lambda: fl.AdaptiveGMS(eta_delta=1.0), fl.ParameterError, "invalid eta_delta = 1"),
    (lambda: fl.AdaptiveGMS(gamma_slip_shape="round"), fl.InputError, 'invalid gamma_slip_shape = "round"'),
    (lambda: fl.PID(kp=float("nan"), ki=0, kd=0), fl.ParameterError, "invalid kp = NaN"),
    (lambda: fl.Oracle(kappa=-1.0), fl.ParameterError, "invalid kappa = -1"),
    (lambda: fl.Triangle(speed_m_per_s=0.0), fl.InputError, "invalid speed: 0"),
    (lambda: fl.Step(amplitude_m=float("inf"), ideal=True), fl.InputError, "invalid amplitude: inf"),
    (lambda: fl.Multisine(frequencies_hz=()), fl.InputError, "invalid frequencies"),
    (lambda: fl.SpeedSweep(period_s=0.0), fl.InputError, "period_s = 0.0"),
    (lambda: fl.Ramp(accel_m_per_s2=-1), fl.InputError, "invalid accel: -1"),
    (lambda: fl.RandomSteps(hold_s=0.0), fl.InputError, "invalid hold: 0"),
    (lambda: fl.Recorded([0, 1, 2], [0, 1, 2]), fl.InputError, ">= 4 samples"),
])
def test_controllers_and_references_are_validated_when_made(make, error, needle):
    with pytest.raises(error, match=re.escape(needle)):
        make()


def _gamma_in_numpy(c):
    """The derivation of Γ_slip, Γ_stick and σ_θ written independently with numpy (LU inverse)."""
    lo, vref = c.speed_interval_m_per_s
    scale = np.diag([vref ** -j for j in range(c.order)])
    if c.gamma_slip_shape == "whitened":
        w = np.linspace(lo / vref, 1.0, 2001)
        a = np.vander(w, c.order, increasing=True)
        g = c.gamma_slip * scale @ np.linalg.inv(a.T @ a / len(w)) @ scale
        g = 0.5 * (g + g.T)
    else:
        g = c.gamma_slip * scale @ scale
    g_stick = c.gamma_stick / c.deflection_ref_m ** 2
    return g, g_stick, c.theta_leak_per_s / max(g_stick, *np.linalg.eigvalsh(g))


@pytest.mark.parametrize("c", [fl.AdaptiveGMS(), fl.AdaptiveGMS(gamma_slip_shape="diagonal"),
                               fl.AdaptiveGMS(order=3, initial_beta=(0.3, 0, 0), speed_interval_m_per_s=(0, 4e-3)),
                               fl.AdaptiveGMS(gamma_stick=1e9, deflection_ref_m=3e-5)])
def test_the_core_derives_the_gains_as_documented(c):
    g, g_stick, sigma = c.gamma_matrices()
    want_g, want_stick, want_sigma = _gamma_in_numpy(c)
    # Γ_slip spans ~16 decades (whitened): compare entrywise relative to each entry's own size
    np.testing.assert_allclose(g, want_g, rtol=1e-9, atol=0)
    assert g_stick == pytest.approx(want_stick, rel=1e-15)
    assert sigma == pytest.approx(want_sigma, rel=1e-9)


def test_bad_pid_and_references():
    with pytest.raises(fl.ParameterError, match="kp"):
        fl.track(PLANT, fl.PID(kp=-1, ki=0, kd=0), fl.Step(), t_end_s=0.01)
    with pytest.raises(fl.InputError, match="accel"):
        fl.track(PLANT, fl.PID.paper_pd(), fl.Triangle(accel_m_per_s2=1e-4), t_end_s=0.1)
    with pytest.raises(fl.InputError, match="t_end"):
        fl.track(PLANT, fl.PID.paper_pd(), fl.Step(), t_end_s=0.0)
    with pytest.raises(fl.InputError, match="sample"):
        fl.track(PLANT, fl.PID.paper_pd(), fl.Step(), t_end_s=0.1, sample_s=-1)


def test_unstable_controller_stops_with_the_time():
    # κ = 2e4 puts the sampled linear loop's pole at |z| = 4.24. (A wild adaptation gain, gamma_slip = 1e9,
    # blew up here before the estimates were projected onto their known set; now it stays bounded.)
    with pytest.warns(fl.StabilityWarning):
        with pytest.raises(fl.SimulationError, match="t = 0.0026"):
            fl.track(PLANT, fl.AdaptiveGMS(kappa=2e4), fl.Multisine(), t_end_s=5.0)
    r = fl.track(PLANT, fl.AdaptiveGMS(gamma_slip=1e9), fl.Multisine(), t_end_s=5.0, record_every=100)
    assert np.abs(r.error).max() < 1e-5


def test_recorded_reference_matches_the_analytic_one():
    tri = fl.Triangle()
    r1 = fl.track(PLANT, fl.PID.paper_pid(), tri, t_end_s=1.0, record_every=10)
    t = np.linspace(0, 1.0, 20001)
    from frictionlab import _core  # noqa: F401  (the analytic reference sampled through a PID-free run)
    x = np.interp(t, r1.time, r1.x_ref)
    r2 = fl.track(PLANT, fl.PID.paper_pid(), fl.Recorded(t, x), t_end_s=1.0, record_every=10)
    assert np.abs(r2.x_ref - r1.x_ref).max() < 1e-8


def test_track_cli_contract(tmp_path):
    out = tmp_path / "a.csv"
    assert main(["track", "--controller", "adaptive", "--reference", "triangle", "--t-end", "1",
                 "--adapt-first", "5", "--out", str(out)]) == 0
    header = out.read_text().splitlines()[0].split(",")
    assert header[:5] == ["t", "x_ref", "x", "u", "friction"]
    for col in ["beta_1", "beta_4", "k_1", "k_4", "m", "delta", "V"]:
        assert col in header
    pd = tmp_path / "pd.csv"
    assert main(["track", "--controller", "pd", "--reference", "random-step", "--seed", "3", "--t-end", "1",
                 "--out", str(pd)]) == 0
    # the plant's states and flags follow, by the model's own names
    # (after the command split by role: the compensation as a signal)
    assert pd.read_text().splitlines()[0] == ("t,x_ref,x,u,friction,u_feedback,u_feedforward,u_compensation,"
                                              + ",".join(f"plant_F_{i}" for i in range(1, 5))
                                              + "," + ",".join(f"plant_stick_{i}" for i in range(1, 5)))
    assert main(["track", "--controller", "pid", "--reference", "step", "--adapt-first", "1",
                 "--out", str(pd)]) == 2
    with pytest.raises(SystemExit) as bad:
        main(["track", "--controller", "adaptive", "--reference", "step", "--adapt-first", "soon", "--out", str(pd)])
    assert bad.value.code == 2


def test_track_cli_adapts_in_table_one_stages(tmp_path, capsys):
    out = tmp_path / "a.csv"
    assert main(["track", "--controller", "adaptive", "--reference", "ramp", "--t-end", "0.5",
                 "--adapt-first", "paper", "--out", str(out)]) == 0
    assert "156 s in Table I's stages" in capsys.readouterr().out


def _k_ratio(run):
    return np.array([run.estimates[f"k_{i}"][-1] for i in range(1, 5)]) / np.array(PLANT.friction.stiffness_n_per_m)


def test_stick_law_learns_k_on_its_displacement_regressor_and_drifts_on_the_estimated_deflection():
    # From Table I's k̂(0) = 1.5 k, 10 s of reversals every 2 s with a raised stick gain. On the
    # displacement since sticking (default) the gradient is unbiased; on F̂(t_s)/k̂ + ∫ẋ it depends on k̂
    # and pushes k̂ up (it blows up by 24 s).
    ref = fl.SpeedSweep(5.3e-3, 4.0)
    _, good = fl.adapt_first(PLANT, fl.AdaptiveGMS(gamma_stick=1e6), 10.0, reference=ref)
    _, bad = fl.adapt_first(PLANT, fl.AdaptiveGMS(gamma_stick=1e6, stick_regressor="deflection"), 10.0, reference=ref)
    assert np.all(np.abs(_k_ratio(good) - 1) < 0.1), _k_ratio(good)
    assert np.all(_k_ratio(bad) > 1.5), _k_ratio(bad)


def test_adapt_in_stages_joins_runs_and_keeps_the_controllers_gains():
    stages = [fl.AdaptationStage(2.0, fl.SpeedSweep(5.3e-3, 16.0)),
              fl.AdaptationStage(1.0, fl.SpeedSweep(5.3e-3, 4.0), {"gamma_stick": 1e6, "gamma_slip": 10.0})]
    base = fl.AdaptiveGMS.paper()
    c, run = fl.adapt_in_stages(PLANT, base, stages)
    assert np.all(np.diff(run.time) > 0) and run.time[-1] == pytest.approx(3.0, abs=2e-3)
    assert c.gamma_stick == base.gamma_stick and c.gamma_slip == base.gamma_slip
    assert c.estimates == run.final_estimates
    j = int(np.searchsorted(run.time, 2.0))  # the join: the estimates carry over
    assert run.estimates["beta_1"][j] == pytest.approx(run.estimates["beta_1"][j - 1], rel=1e-3)
    assert run.plant_sticking.shape == (4, len(run.time))
    assert run.plant_steps >= 30_000  # at least one per sample over both stages
    with pytest.raises(fl.InputError, match="gama_stick"):
        fl.adapt_in_stages(PLANT, base, [fl.AdaptationStage(1.0, fl.Step(), {"gama_stick": 1.0})])
    with pytest.raises(fl.InputError, match="stages"):
        fl.adapt_in_stages(PLANT, base, [])


def test_plant_steps_count_the_integrators_steps():
    coarse = fl.track(PLANT, fl.PID.paper_pd(), fl.Triangle(), t_end_s=0.5, record_every=100)
    fine = fl.track(PLANT, fl.PID.paper_pd(), fl.Triangle(), t_end_s=0.5, dt_s=1e-5, record_every=100)
    samples = 5_000
    # one step per sample, and more at located switches; ten per sample with dt = Ts/10
    assert samples <= coarse.plant_steps < 1.1 * samples
    assert 10 * samples <= fine.plant_steps < 1.1 * 10 * samples


def test_a_closed_loop_records_the_plants_block_forces_as_an_open_loop_run_does():
    r = fl.track(PLANT, fl.PID.paper_pd(), fl.Triangle(), t_end_s=0.6, record_every=7)
    assert r.plant_block_forces.shape == (4, len(r.time))
    np.testing.assert_allclose(r.plant_block_forces.sum(axis=0), r.friction, rtol=0, atol=1e-12)
    # a sticking block's force is within its threshold, a slipping one's at most alpha_i F_S (Lemma 1)
    assert np.all(np.abs(r.plant_block_forces) <= 0.25 * 1.05 + 1e-12)


def test_a_recorded_run_is_one_buffer_of_contiguous_columns():
    """Every recorded signal is a contiguous view into the one buffer Rust filled (no copy, no
    per-sample Python), each as long as the run's samples; V too, completed in place by the truth room."""
    r = fl.track(PLANT, fl.AdaptiveGMS.paper(), fl.Triangle(), t_end_s=0.0503, record_every=2)
    n = len(r.time)
    assert n == 503 // 2 + 2  # every 2nd sample from the first, and the last (t = 0.0503 s)
    assert r.time[-1] == 0.0503 and r.time[1] == 2e-4

    def root(a):
        while isinstance(a.base, np.ndarray):
            a = a.base
        return a

    views = [r.time, r.x, r.v, r.u, r.friction, r.x_ref, r.v_ref, r.a_ref, r.x_measured, r.v_measured,
             r.u_command, *r.terms.values(), *r.plant_block_forces,
             *r.estimates.values()]
    assert "V" in r.estimates and "V0" not in r.estimates
    buffer = root(r.x)
    for a in views:
        assert a.shape == (n,) and a.flags.c_contiguous and root(a) is buffer
    assert r.plant_sticking.shape == (4, n) and r.plant_sticking.dtype == bool
    # ideal sensing and actuation: what the controller saw and commanded is the plant's
    assert np.array_equal(r.x_measured, r.x) and np.array_equal(r.u_command, r.u)
    assert np.array_equal(sum(r.terms.values()), r.u)  # u = ((ff + fb) + friction) + robust, as summed here


@pytest.mark.parametrize("name", sorted(fl.CONTROLLERS))
def test_every_controllers_command_splits_into_feedback_feedforward_and_compensation(name, tmp_path):
    """The compensation as a signal: every term a controller reports has a role, the three roles sum
    to the command, and track's CSV carries them."""
    from frictionlab.simulate.result import TERM_ROLES

    plant = fl.Plant.paper()
    model = fl.Plant(1.0, fl.LuGre.benchmark()) if name == "lugre-observer" else None
    ctrl = fl.make_controller(name, plant, model=model)
    r = fl.track(plant, ctrl, fl.Triangle(), t_end_s=0.2)
    assert set(r.terms) <= set(TERM_ROLES), set(r.terms) - set(TERM_ROLES)
    total = r.u_feedback + r.u_feedforward + r.u_compensation
    assert np.allclose(total, r.u_command, rtol=1e-12, atol=1e-12 * np.abs(r.u_command).max())
    if name in ("pd", "pid"):
        assert not r.u_compensation.any()
    else:
        assert np.abs(r.u_compensation).max() > 0.1  # N: friction of about 1 N on the triangle
    cols = fl.io.read_csv_columns(r.to_csv(tmp_path / "t.csv"), ["u_feedback", "u_feedforward", "u_compensation"],
                                  allow_extra=True)
    assert np.array_equal(cols["u_compensation"], r.u_compensation)
