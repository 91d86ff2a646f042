"""Friction terms around any model (offset, viscous asymmetry, position map, level drift)."""
import math

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.io import plant_from_dict, plant_to_dict

TERMS = fl.Terms(offset_n=-0.2, viscous_asymmetry_n_s_per_m=3.0, map_period_m=2e-3, map_cos_n=[0.05, 0.0],
                 map_sin_n=[0.0, 0.02], drift_amplitude=-0.3, drift_time_constant_s=0.4, drift_rate_per_s=0.01)


def _level(t):
    return 1.0 - 0.3 * (1.0 - np.exp(-t / 0.4)) + 0.01 * t


def _map(x):
    w = 2 * np.pi * x / 2e-3
    return 0.05 * np.cos(w) + 0.02 * np.sin(2 * w)


@pytest.mark.parametrize("model", [fl.GMS.paper(), fl.LuGre.benchmark(), fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=1.0),
                                   fl.MaxwellSlip(stiffness_n_per_m=[1e4, 5e3], thresholds_n=[0.2, 0.3])],
                         ids=lambda m: m.kind)
def test_under_prescribed_motion_the_terms_add_to_the_scaled_model_exactly(model):
    # independent of the core: the model alone, scaled and added to in numpy, from a motion that
    # starts away from x = 0 and t = 0
    t = np.linspace(2.0, 3.0, 2001)
    x = 0.004 + 1e-3 * np.sin(2 * np.pi * 1.5 * t)
    plain = fl.simulate_motion(model, t, x)
    wrapped = fl.simulate_motion(fl.WithTerms(model, TERMS), t, x)
    v = plain.v
    want = _level(t) * plain.friction - 0.2 + 3.0 * np.abs(v) + _map(x)
    np.testing.assert_allclose(wrapped.friction[1:], want[1:], rtol=0, atol=1e-12)
    assert wrapped.state_names[-2:] == ("terms_x", "terms_t")


def test_a_parameter_file_round_trips_its_terms_and_refuses_an_unknown_one(tmp_path):
    plant = fl.Plant(2.0, fl.WithTerms(fl.LuGre.benchmark(), TERMS))
    d = plant_to_dict(plant)
    assert d["friction"]["terms"]["offset_n"] == -0.2 and d["friction"]["model"] == "lugre"
    assert plant_from_dict(d) == plant
    d["friction"]["terms"]["offset"] = 1.0
    with pytest.raises(fl.InputError, match="unknown key 'offset'"):
        plant_from_dict(d)


def test_the_model_based_compensator_with_the_plants_position_map_removes_its_ripple():
    ripple = fl.Terms(map_period_m=1e-3, map_cos_n=[0.1], map_sin_n=[0.05])
    plant = fl.Plant(1.0, fl.WithTerms(fl.GMS.paper(), ripple))
    without = fl.track(plant, fl.ModelBased.from_plant(fl.Plant.paper()), fl.Triangle(), t_end_s=1.0)
    with_map = fl.track(plant, fl.ModelBased.from_plant(plant), fl.Triangle(), t_end_s=1.0)
    assert with_map.rms() < without.rms() / 100, (with_map.rms(), without.rms())


def test_invalid_terms_are_named_and_wrong_types_are_type_errors():
    with pytest.raises(fl.ParameterError, match="map_period_m"):
        fl.WithTerms(fl.GMS.paper(), fl.Terms(map_cos_n=[0.1], map_sin_n=[0.0]))
    with pytest.raises(fl.ParameterError, match="drift_time_constant_s"):
        fl.WithTerms(fl.GMS.paper(), fl.Terms(drift_amplitude=0.1))
    with pytest.raises(fl.InputError, match="map_sin_n"):
        fl.WithTerms(fl.GMS.paper(), fl.Terms(map_period_m=1.0, map_cos_n=[0.1]))
    with pytest.raises(TypeError, match="offset_n"):
        fl.Terms(offset_n="a lot")
    with pytest.raises(TypeError, match="model"):
        fl.WithTerms("gms", fl.Terms())
    with pytest.raises(TypeError, match="friction"):
        fl.Plant(1.0, "gms")


def test_a_warm_up_lowers_the_friction_as_its_level_says():
    warm = fl.Terms(drift_amplitude=-0.4, drift_time_constant_s=5.0)
    m = fl.WithTerms(fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=1.0), warm)
    t = np.array([0.0, 100.0])
    r = fl.simulate_motion(m, t, np.array([0.0, 1.0]))   # sliding at 1 cm/s for 100 s
    assert math.isclose(r.friction[-1], 1.0 * (1 - 0.4 * (1 - math.exp(-20.0))), rel_tol=1e-12)
