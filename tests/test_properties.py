"""Property-based checks through the Python API: model invariants, and no panic for any input."""
import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import frictionlab as fl

levels = st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=8)
durations = st.lists(st.floats(1e-3, 0.04), min_size=3, max_size=8)


@given(levels, durations)
def test_lemma_1_slipping_forces_stay_below_alpha_fs(us, ds):
    n = min(len(us), len(ds))
    t = np.concatenate([[0.0], np.cumsum(ds[:n])])
    # record every 0.2 ms within each hold
    fine_t = np.unique(np.concatenate([np.arange(a, b, 2e-4) for a, b in zip(t[:-1], t[1:])] + [t[-1:]]))
    idx = np.clip(np.searchsorted(t, fine_t, side="right") - 1, 0, n - 1)
    u = np.asarray(us[:n])[idx]
    r = fl.simulate(fl.Plant.paper(), fl.ForceProfile(fine_t, u))
    bound = 0.25 * 1.05 * (1 + 1e-12)
    assert np.all(np.abs(r.block_forces[~r.sticking]) <= bound)
    assert np.all(np.abs(r.block_forces) <= bound)


anything = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10))


@given(anything, anything, anything, anything, anything, anything)
def test_any_parameters_either_work_or_raise_a_named_value_error(k, a, c, fc, fs, m):
    try:
        curve = fl.ExponentialStribeck(coulomb_n=fc, static_n=fs, stribeck_velocity_m_per_s=1e-3, shape=0.8)
        plant = fl.Plant(mass_kg=m, friction=fl.GMS([k, 1e4], [a, 1.0 - a] if isinstance(a, float) else [a, a], c, curve))
    except ValueError as e:
        assert str(e).startswith("invalid ")
        return
    assert all(math.isfinite(v) and v > 0 for v in (plant.mass_kg, c, fc))
    try:
        r = fl.simulate(plant, 0.5, t_end_s=0.01)
    except fl.SimulationError as e:
        # valid but absurd values (say m = 1e-302 kg) may blow up: then the error must say when
        assert "non-finite at t = " in str(e)
        return
    assert np.all(np.isfinite(r.x))


times = st.one_of(st.floats(-1.0, 1.0), st.sampled_from([float("nan"), float("inf"), -float("inf"), 0.0]))
forces = st.one_of(st.floats(-5.0, 5.0), st.sampled_from([float("nan"), float("inf")]))


@given(st.lists(times, min_size=1, max_size=6), st.lists(forces, min_size=1, max_size=6))
def test_any_profile_either_runs_or_raises_a_named_input_error(t, u):
    try:
        r = fl.simulate(fl.Plant.paper(), fl.ForceProfile(t, u), dt_s=1e-3)
    except fl.InputError as e:
        assert str(e).startswith("invalid ")
    except fl.SimulationError as e:
        assert "t = " in str(e)
    else:
        assert len(r.time) == len(t)


def test_absurd_durations_are_refused_not_run():
    import pytest
    with pytest.raises(fl.InputError, match="max_steps"):
        fl.simulate(fl.Plant.paper(), fl.ForceProfile([0.0, 1e308], [0.0, 0.0]))
    with pytest.raises(fl.InputError, match="max_steps"):
        fl.simulate(fl.Plant.paper(), 0.0, t_end_s=10.0, max_steps=1000)
