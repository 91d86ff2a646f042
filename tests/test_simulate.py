import numpy as np
import pytest

import frictionlab as fl
from frictionlab.simulate.reference import python_rk4_zoh, solve_ivp_zoh


def test_default_dt_matches_an_independent_solve_ivp_reference(reversal_profile):
    """The CLI contract: the default dt agrees with an exact solution to <= 1e-9 m."""
    t, u = reversal_profile
    plant = fl.Plant.paper()
    x_ref, v_ref = solve_ivp_zoh(plant, t, u)
    r = fl.simulate(plant, fl.ForceProfile(t, u))
    err = np.abs(r.x - x_ref).max()
    assert r.breakaway_counts.sum() + r.stick_counts.sum() >= 40
    assert err <= 1e-9
    # in fact far below: measured 1.6e-13 m
    assert err <= 1e-11, err
    np.testing.assert_allclose(r.v, v_ref, atol=1e-9)


def test_fourth_order_against_the_independent_reference(reversal_profile):
    t, u = reversal_profile
    plant = fl.Plant.paper()
    x_ref, _ = solve_ivp_zoh(plant, t, u)
    dts = np.array([4e-4, 2e-4, 1e-4])
    errs = [np.abs(fl.simulate(plant, (t, u), dt_s=dt).x - x_ref).max() for dt in dts]
    order = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert order > 3.5, (errs, order)
    naive = np.abs(fl.simulate(plant, (t, u), dt_s=1e-4, switching="step-end").x - x_ref).max()
    assert naive > 1e4 * errs[-1]


def test_pure_python_loop_agrees_with_the_naive_core_mode(reversal_profile):
    t, u = reversal_profile
    plant = fl.Plant.paper()
    x_py, _ = python_rk4_zoh(plant, t, u, dt=2e-4)
    x_core = fl.simulate(plant, (t, u), dt_s=2e-4, switching="step-end").x
    np.testing.assert_allclose(x_core, x_py, atol=1e-12)


def test_callable_and_constant_forces():
    plant = fl.Plant.paper()
    r = fl.simulate(plant, lambda t: 1.3 * np.sin(2 * np.pi * 6 * t), t_end_s=0.5, dt_s=1e-4, record_every=10)
    assert r.time[0] == 0.0 and r.time[-1] == 0.5
    np.testing.assert_allclose(np.diff(r.time), 1e-3, rtol=1e-9)
    assert r.breakaway_counts.sum() >= 8
    # an undamped presliding spring overshoots a step to twice its force. The threshold falls with
    # speed (alpha_i s(v)): 0.1 N peaks at 8 µm, 0.08 N on block 1, and at most 0.63 mm/s, where
    # block 1's threshold is still 0.16 N, so nothing breaks away (0.2 N would break block 1)
    c = fl.simulate(plant, 0.1, t_end_s=0.1)
    assert c.breakaway_counts.sum() == 0
    assert c.x.max() == pytest.approx(2 * 0.1 / 25e3, rel=1e-6)
    assert fl.simulate(plant, 0.2, t_end_s=0.1).breakaway_counts[0] == 1


def test_record_every_keeps_the_last_sample(reversal_profile):
    t, u = reversal_profile
    full = fl.simulate(fl.Plant.paper(), (t, u))
    dec = fl.simulate(fl.Plant.paper(), (t, u), record_every=4)
    np.testing.assert_array_equal(dec.time, [0.0, 0.12, 0.24, 0.3])
    np.testing.assert_array_equal(dec.x, full.x[[0, 4, 8, 10]])


def test_switch_log_matches_counts(reversal_profile):
    t, u = reversal_profile
    r = fl.simulate(fl.Plant.paper(), (t, u), log_switches=1000)
    assert len(r.switches) == r.breakaway_counts.sum() + r.stick_counts.sum()
    sticks = r.switches.kind == "stick"
    np.testing.assert_allclose(r.switches.v[sticks], 0.0, atol=1e-15)
    assert np.all(np.diff(r.switches.time) >= 0)


def test_initial_state_and_its_validation():
    plant = fl.Plant.paper()
    r = fl.simulate(plant, 0.0, t_end_s=0.05, initial=fl.InitialState(x_m=1e-6, v_m_per_s=1e-3))
    assert r.x[0] == 1e-6 and r.v[0] == 1e-3
    with pytest.raises(fl.InputError, match=r"initial forces\[0\]"):
        fl.simulate(plant, 0.0, t_end_s=0.05, initial=fl.InitialState(block_forces_n=[1.0, 0, 0, 0]))
    with pytest.raises(fl.InputError, match="initial forces"):
        fl.simulate(plant, 0.0, t_end_s=0.05, initial=fl.InitialState(block_forces_n=[0.0]))


@pytest.mark.parametrize("kw, needle", [
    (dict(dt_s=0.0), "invalid dt"), (dict(dt_s=-1e-4), "invalid dt"), (dict(dt_s=float("nan")), "invalid dt"),
    (dict(record_every=0), "record_every"), (dict(switching="magic"), "switching"),
])
def test_bad_options(kw, needle):
    with pytest.raises(fl.InputError, match=needle):
        fl.simulate(fl.Plant.paper(), ([0.0, 0.1], [0.0, 0.0]), **kw)


@pytest.mark.parametrize("t, u, needle", [
    ([0.0, 0.1, 0.1], [0, 0, 0], r"t\[2\]"),
    ([0.0, 0.2, 0.1], [0, 0, 0], r"t\[2\]"),
    ([0.0, float("nan")], [0, 0], r"t\[1\]"),
    ([0.0, 0.1], [0, float("nan")], r"u\[1\]"),
    ([0.0, 0.1], [0], "u"),
    ([0.0], [0], "at least 2"),
])
def test_bad_profiles(t, u, needle):
    with pytest.raises(fl.InputError, match=needle):
        fl.simulate(fl.Plant.paper(), fl.ForceProfile(t, u))


def test_force_function_errors_propagate():
    def bad(t):
        if t > 0.01:
            raise KeyError("boom")
        return 0.0
    with pytest.raises(KeyError, match="boom"):
        fl.simulate(fl.Plant.paper(), bad, t_end_s=0.02)
    with pytest.raises(fl.InputError, match="u\\(t\\) returned NaN"):
        fl.simulate(fl.Plant.paper(), lambda t: float("nan") if t > 0.01 else 0.0, t_end_s=0.02)
    with pytest.raises(fl.InputError, match="t_end"):
        fl.simulate(fl.Plant.paper(), lambda t: 0.0)


def test_blow_up_says_when():
    with pytest.raises(fl.SimulationError, match=r"non-finite at t = \d"):
        fl.simulate(fl.Plant.paper(), lambda t: float(np.exp(800.0 * t)), t_end_s=1.0)
    curve = fl.PolynomialStribeck([1.0, -1000.0])
    plant = fl.Plant(1.0, fl.GMS([1e4], [1.0], 24.0, curve))
    with pytest.raises(fl.SimulationError, match="Stribeck curve is not positive"):
        fl.simulate(plant, 3.0, t_end_s=1.0)


def test_result_helpers(tmp_path, reversal_profile):
    r = fl.simulate(fl.Plant.paper(), reversal_profile)
    cols = r.columns()
    assert list(cols)[:5] == ["t", "x", "v", "u", "friction"]
    np.testing.assert_allclose(r.block_forces.sum(axis=0), r.friction, atol=1e-15)
    path = r.to_csv(tmp_path / "out.csv")
    back = np.genfromtxt(path, delimiter=",", names=True)
    np.testing.assert_array_equal(back["x"], r.x)
    axes = r.plot()
    assert len(axes) == 3


def test_motion_friction_is_exact_and_validated():
    g = fl.GMS.paper()
    t = np.linspace(0, 0.02, 3)
    r = fl.simulate_motion(g, t, 1e-3 * t)
    # sticking is a spring for block 1 until 0.25*s(1e-3)/1e4 m: at 10 µm it still sticks
    assert r.block_forces[0, 1] == pytest.approx(1e4 * 1e-5, rel=1e-12)
    with pytest.raises(fl.InputError, match=r"x\[1\]"):
        fl.simulate_motion(g, [0.0, 1.0], [0.0, float("inf")])
    with pytest.raises(fl.InputError, match=r"t\[1\]"):
        fl.simulate_motion(g, [0.0, 0.0], [0.0, 1.0])
