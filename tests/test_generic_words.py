"""Results name every model's states by the model's own names; the GMS words stay GMS's."""
import warnings

import numpy as np
import pytest

import frictionlab as fl


def test_a_lugre_run_gives_its_z_as_states_and_warns_where_asked_for_block_forces():
    r = fl.simulate(fl.Plant(1.0, fl.LuGre.benchmark()), 1.2, t_end_s=0.01)
    assert r.state_names == ("z",) and r.states.shape == (1, len(r.time))
    assert "z" in r.columns() and "F_1" not in r.columns()
    with pytest.warns(DeprecationWarning, match="use .states"):
        z = r.block_forces
    assert np.array_equal(z, r.states)  # the old behaviour, kept


def test_a_gms_run_keeps_its_words_without_a_warning_and_they_are_views():
    r = fl.simulate(fl.Plant.paper(), 0.5, t_end_s=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert r.blocks == 4 and r.block_forces.base is not None
        np.testing.assert_array_equal(r.block_forces, r.states)
        np.testing.assert_array_equal(r.sticking, r.flags)


def test_a_closed_loop_names_the_plants_states_and_writes_them():
    plant = fl.Plant(1.0, fl.WithTerms(fl.LuGre.benchmark(), fl.Terms(offset_n=0.1)))
    r = fl.track(plant, fl.PID.paper_pd(), fl.Triangle(), t_end_s=0.05, record_every=10)
    assert r.state_names == ("z", "terms_x", "terms_t") and r.flag_names == ("moving_positive",)
    cols = r.columns()
    np.testing.assert_array_equal(cols["plant_terms_x"], r.x)  # the terms' position is the plant's
    assert r.plant_states.shape == (3, len(r.time))
    with pytest.warns(DeprecationWarning):
        r.plant_block_forces


def test_initial_block_forces_on_a_bristle_model_warns():
    with pytest.warns(DeprecationWarning, match="initial_states"):
        fl.simulate_motion(fl.LuGre.benchmark(), [0.0, 1.0], [0.0, 1e-6], initial_block_forces=[0.0])


def test_names_carry_their_units_and_the_old_ones_still_work_with_a_warning():
    new = fl.track(fl.Plant.paper(), fl.PID.paper_pd(), fl.Step(1e-4), t_end_s=0.01, dt_s=5e-5)
    with pytest.warns(DeprecationWarning, match=r"track\(t_end=...\) is deprecated: use t_end_s"):
        old = fl.track(fl.Plant.paper(), fl.PID.paper_pd(), fl.Step(1e-4), t_end=0.01, dt_s=5e-5)
    assert np.array_equal(new.x, old.x)
    with pytest.warns(DeprecationWarning, match="dt_s"):
        fl.simulate(fl.Plant.paper(), 0.5, t_end_s=0.01, dt=1e-4)
    with pytest.raises(TypeError, match="both t_end_s= and its old name t_end="):
        fl.simulate(fl.Plant.paper(), 0.5, t_end_s=0.01, t_end=0.01)
