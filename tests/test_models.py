import dataclasses
import math

import numpy as np
import pytest

import frictionlab as fl

S = fl.ExponentialStribeck.paper()


def gms(**kw):
    args = dict(stiffness_n_per_m=[1e4, 7e3], alpha=[0.5, 0.5], c_n_per_s=24.0, stribeck=S)
    args.update(kw)
    return fl.GMS(**args)


@pytest.mark.parametrize("kw, field, value", [
    (dict(coulomb_n=float("nan")), "coulomb_n", "NaN"),
    (dict(coulomb_n=0.0), "coulomb_n", "0"),
    (dict(static_n=0.1), "static_n", "0.1"),
    (dict(stribeck_velocity_m_per_s=-1e-3), "stribeck_velocity_m_per_s", "-0.001"),
    (dict(stribeck_velocity_m_per_s=float("inf")), "stribeck_velocity_m_per_s", "inf"),
    (dict(shape=0.0), "shape", "0"),
])
def test_exponential_stribeck_names_the_bad_field(kw, field, value):
    args = dict(coulomb_n=0.2, static_n=1.05, stribeck_velocity_m_per_s=1e-3, shape=0.78)
    args.update(kw)
    with pytest.raises(fl.ParameterError) as e:
        fl.ExponentialStribeck(**args)
    assert f"invalid {field} = {value}" in str(e.value)


@pytest.mark.parametrize("kw, needle", [
    (dict(stiffness_n_per_m=[1e4, -1.0]), "stiffness_n_per_m[1] = -1"),
    (dict(stiffness_n_per_m=[1e4, 0.0]), "stiffness_n_per_m[1] = 0"),
    (dict(stiffness_n_per_m=[float("nan"), 1.0]), "stiffness_n_per_m[0] = NaN"),
    (dict(stiffness_n_per_m=[], alpha=[]), "stiffness_n_per_m"),
    (dict(alpha=[0.5, 0.6]), "sum(alpha) = 1.1"),
    (dict(alpha=[0.5]), "alpha"),
    (dict(alpha=[1.5, -0.5]), "alpha[1] = -0.5"),
    (dict(c_n_per_s=0.0), "c_n_per_s = 0"),
    (dict(c_n_per_s=float("nan")), "c_n_per_s = NaN"),
    (dict(viscous_n_s_per_m=-1.0), "viscous_n_s_per_m = -1"),
])
def test_gms_names_the_bad_field(kw, needle):
    with pytest.raises(fl.ParameterError) as e:
        gms(**kw)
    assert needle in str(e.value)


def test_alpha_sum_tolerates_decimal_round_off():
    g = gms(stiffness_n_per_m=[1, 2, 3], alpha=[0.1, 0.2, 0.7])
    assert g.blocks == 3


@pytest.mark.parametrize("mass", [0.0, -1.0, float("nan"), float("inf")])
def test_plant_rejects_bad_mass(mass):
    with pytest.raises(fl.ParameterError, match="mass_kg"):
        fl.Plant(mass_kg=mass, friction=fl.GMS.paper())


def test_a_wrong_type_is_a_type_error_and_a_bad_value_an_input_error():
    with pytest.raises(TypeError, match="c_n_per_s"):
        gms(c_n_per_s="fast")
    with pytest.raises(TypeError, match="stiffness_n_per_m"):
        gms(stiffness_n_per_m="stiff")
    with pytest.raises(fl.InputError, match="slip_law"):
        gms(slip_law="lugre")
    with pytest.raises(TypeError, match="friction"):
        fl.Plant(mass_kg=1.0, friction=None)
    assert issubclass(fl.ParameterError, ValueError) and issubclass(fl.InputError, ValueError)
    assert issubclass(fl.SimulationError, RuntimeError)


def test_polynomial_curve_and_limits():
    p = fl.PolynomialStribeck([1.0, -100.0, 0.0, 1e3], speed_limits_m_per_s=(1e-4, 2e-3))
    v = np.array([0.0, 1e-3, 1.0])
    w = np.clip(v, 1e-4, 2e-3)
    np.testing.assert_allclose(p(v), 1.0 - 100.0 * w + 1e3 * w ** 3, rtol=1e-15)
    with pytest.raises(fl.ParameterError, match="speed_limits_m_per_s.hi"):
        fl.PolynomialStribeck([1.0], speed_limits_m_per_s=(2e-3, 1e-3))
    with pytest.raises(fl.ParameterError, match="coefficients"):
        fl.PolynomialStribeck([])
    assert p.order == 4


def test_exponential_curve_values():
    v = np.array([0.0, 98e-5, 1.0])
    want = 0.2 + 0.85 * np.exp(-(v / 98e-5) ** 0.78)
    np.testing.assert_allclose(S(v), want, rtol=1e-14)
    assert S(-98e-5) == pytest.approx(0.2 + 0.85 / math.e, rel=1e-14)


def test_models_are_immutable():
    with pytest.raises(dataclasses.FrozenInstanceError, match="cannot assign to field 'mass_kg'"):
        fl.Plant.paper().mass_kg = 2.0
