"""The registries: one list of models, of controllers and of the adaptive design, each read by every
layer above it instead of copied."""
import dataclasses
import math

import pytest

import frictionlab as fl
from frictionlab import _core


def test_the_python_design_is_the_cores_list_in_order_with_its_defaults():
    core = _core.adaptive_design_defaults()
    fields = [f for f in dataclasses.fields(fl.AdaptiveGMS) if f.init and f.name != "estimates"]
    assert [f.name for f in fields] == [n for n, _ in core]
    for f, (name, default) in zip(fields, core):
        assert f.default == default, name
    # and the core's paper design is what the C ABI's tests check the C struct against


def test_a_changed_design_field_reaches_the_core():
    """A field set in Python is the one the core derives its gains from (design.rs: σ_θ is
    theta_leak_per_s over the fastest of Γ's rates; Γ_stick is gamma_stick over deflection_ref²), and
    the one the compensator runs: a different κ commands a different force."""
    base = fl.AdaptiveGMS()
    slip, stick, sigma = base.gamma_matrices()
    slip2, stick2, sigma2 = fl.AdaptiveGMS(theta_leak_per_s=2 * base.theta_leak_per_s).gamma_matrices()
    assert sigma2 == pytest.approx(2 * sigma, rel=1e-15)
    assert stick2 == stick and (slip2 == slip).all()
    _, stick3, _ = fl.AdaptiveGMS(gamma_stick=3 * base.gamma_stick).gamma_matrices()
    assert stick3 == pytest.approx(3 * stick, rel=1e-15)
    _, stick4, _ = fl.AdaptiveGMS(deflection_ref_m=2 * base.deflection_ref_m).gamma_matrices()
    assert stick4 == pytest.approx(stick / 4, rel=1e-15)
    run = lambda c: fl.track(fl.Plant.paper(), c, fl.Triangle(), t_end_s=0.02).u_command  # noqa: E731
    assert (run(base) != run(fl.AdaptiveGMS(kappa=2 * base.kappa))).any()


def test_a_design_field_of_the_wrong_type_is_a_type_error_naming_it():
    with pytest.raises(TypeError, match="kappa"):
        fl.AdaptiveGMS(kappa="fast")
    with pytest.raises(TypeError, match="positional"):
        fl.AdaptiveGMS(4, 4, 200.0)
    with pytest.raises(TypeError, match='design field "kapa"'):
        _core.AdaptiveGms(kapa=1.0)
    # a value of the right type but invalid is a ValueError naming the field
    with pytest.raises(ValueError, match="kappa"):
        fl.AdaptiveGMS(kappa=-1.0)


def test_u_max_none_and_inf_are_the_same_unlimited_compensator():
    assert math.isinf(fl.AdaptiveGMS().u_max_n)
    r1 = fl.track(fl.Plant.paper(), fl.AdaptiveGMS(u_max_n=None), fl.Triangle(), t_end_s=0.05)
    r2 = fl.track(fl.Plant.paper(), fl.AdaptiveGMS(), fl.Triangle(), t_end_s=0.05)
    assert (r1.u == r2.u).all()


def test_the_model_registry_is_the_python_model_list():
    assert list(_core.MODEL_KINDS) == [c.kind for c in fl.models.FRICTION_MODELS]
    assert list(fl.models.MODELS) == list(_core.MODEL_KINDS) == [k for k, _ in _core.model_parameters()]


EXAMPLES = [fl.GMS.paper(), fl.LuGre.benchmark(), fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=1.0, viscous_n_s_per_m=0.1),
            fl.ElastoPlastic(sigma0_n_per_m=1e5, sigma1_n_s_per_m=300.0, viscous_n_s_per_m=0.4,
                             breakaway_deflection_m=5e-6, stribeck=fl.ExponentialStribeck(1.0, 1.5, 1e-3, 2.0)),
            fl.MaxwellSlip(stiffness_n_per_m=[1e4, 5e3], thresholds_n=[0.2, 0.3]),
            fl.StaticFriction(stribeck=fl.ExponentialStribeck(1.0, 1.5, 1e-3, 2.0), viscous_n_s_per_m=0.2),
            fl.LuGre(sigma0_n_per_m=1e5, sigma1_n_s_per_m=300.0, viscous_n_s_per_m=0.0,
                     stribeck=fl.PolynomialStribeck([1.0, 10.0], (0.0, 0.01)), micro_damping_velocity_m_per_s=1e-3)]


@pytest.mark.parametrize("model", EXAMPLES, ids=lambda m: m.kind)
def test_every_models_parameters_are_its_fields_with_units_and_its_file_round_trips(model):
    cls = type(model)
    names = [p.name for p in cls.parameters()]
    assert set(names) == {f.name for f in dataclasses.fields(cls) if f.init}
    for p in cls.parameters():
        assert (p.unit != "") == (p.shape in ("scalar", "per-element")), p
    assert cls.from_dict(model.to_dict()) == model
    assert list(model.to_dict())[1:] == [n for n in names if getattr(model, n) is not None]


def test_a_required_parameter_left_out_of_a_file_is_named():
    d = fl.LuGre.benchmark().to_dict()
    del d["sigma1_n_s_per_m"]
    with pytest.raises(fl.InputError, match="needs 'sigma1_n_s_per_m'"):
        fl.LuGre.from_dict(d)
    d = fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=1.0).to_dict()
    d["sigma9"] = 1.0
    with pytest.raises(fl.InputError, match="unknown key 'sigma9'"):
        fl.Dahl.from_dict(d)


def test_the_model_based_compensator_runs_over_every_model_in_a_sweep():
    # before the registry, a sweep's model-based compensator had to be GMS; now any model's plant
    # and compensator go through the one controller registry (here with the plant's own model, so the
    # error is the feedback's alone: below the PD's by orders of magnitude)
    jobs = []
    for plant in (fl.Plant(1.0, fl.LuGre.benchmark()), fl.Plant.paper()):
        for c in (fl.ModelBased.from_plant(plant), fl.PID.paper_pd()):
            jobs.append((plant._handle, c._core(plant), fl.Triangle()._core(0.5), None, None))
    rows = _core.track_batch(jobs, sample=1e-4, t_end=0.5, metrics_from=0.25, record_every=10, threads=2)
    for k in (0, 2):
        mb, pd = rows[k][0], rows[k + 1][0]
        assert rows[k][4] is None and mb < pd / 20, (k, mb, pd)


def test_a_controller_that_is_not_registered_is_a_type_error():
    with pytest.raises(TypeError, match="invalid controller"):
        _core.simulate_closed_loop(fl.Plant.paper()._handle, object(), fl.Triangle()._core(1.0),
                                   t_end=0.01, sample=1e-4, dt=1e-4)


def test_the_cores_controller_registry_builds_each_controller_from_its_parameter_list():
    """A controller of the core's registry (PID today) is built by the binding's one class from the
    core's list of its parameters: the list carries the units, the class's fields are its names, and
    what cannot be built is named."""
    from frictionlab.control.controllers import CONTROLLER_PARAMETERS

    assert list(CONTROLLER_PARAMETERS) == ["pid", "dob", "feedforward", "friedland-park"]
    # each one's Python class has its parameters as its fields, in the core's order
    for cls in (fl.PID, fl.DOB, fl.FrictionFeedforward, fl.FriedlandPark):
        assert [f.name for f in dataclasses.fields(cls)] == [p.name for p in CONTROLLER_PARAMETERS[cls.kind]]
    pid = CONTROLLER_PARAMETERS["pid"]
    assert [(p.name, p.unit) for p in pid] == [("kp", "N/m"), ("ki", "N/(m s)"), ("kd", "N s/m"),
                                               ("integral_limit_n", "N"), ("derivative", "")]
    assert pid[-1].choices == ("error", "measurement")
    assert [f.name for f in dataclasses.fields(fl.PID)] == [p.name for p in pid]
    c = fl.PID.paper_pid()._core(None)
    assert isinstance(c, _core.Controller) and c.kind == "pid"
    with pytest.raises(fl.InputError, match='"kq" for controller "pid"'):
        _core.Controller("pid", {"kq": 1.0, "kd": 1.0})
    with pytest.raises(fl.InputError, match='controller "pid": kp is required'):
        _core.Controller("pid", {"kd": 1.0})
    with pytest.raises(TypeError, match="invalid kp: expected a number"):
        _core.Controller("pid", {"kp": "fast", "kd": 1.0})
    with pytest.raises(fl.ParameterError, match="invalid kd = -1"):
        _core.Controller("pid", {"kp": 1.0, "kd": -1.0})
    with pytest.raises(fl.InputError, match='invalid controller = "pd2"'):
        _core.Controller("pd2", {})
    with pytest.raises(fl.InputError, match="invalid derivative = 'velocity'"):
        fl.PID(kp=1.0, ki=0.0, kd=1.0, derivative="velocity")


def test_the_model_constructor_names_what_it_cannot_build():
    curve = fl.ExponentialStribeck.paper()._handle
    with pytest.raises(fl.InputError, match='"sigma2" for model "lugre"'):
        _core.Friction.of_kind("lugre", {"sigma2": 1.0})
    with pytest.raises(fl.InputError, match='model "lugre": sigma0_n_per_m is required'):
        _core.Friction.of_kind("lugre", {"sigma1_n_s_per_m": 1.0, "stribeck": curve})
    with pytest.raises(TypeError, match="invalid stribeck: expected a StribeckCurve"):
        _core.Friction.of_kind("lugre", {"sigma0_n_per_m": 1e5, "sigma1_n_s_per_m": 1.0, "stribeck": 1.0})
    with pytest.raises(fl.InputError, match="invalid slip_law = 'fast'"):
        fl.GMS(stiffness_n_per_m=[1e4], alpha=[1.0], c_n_per_s=24.0, stribeck=fl.ExponentialStribeck.paper(),
               slip_law="fast")
    with pytest.raises(fl.InputError, match='invalid model = "coulomb"'):
        _core.Friction.of_kind("coulomb", {})


def test_every_model_has_an_identification_search_space_and_no_model_carries_one():
    """The search spaces live with identification, keyed by the model's kind (a new model without
    one fails here); the model classes know nothing of how they are identified."""
    from frictionlab.identify.spaces import SEARCH_SPACES, search_space

    assert list(SEARCH_SPACES) == [c.kind for c in fl.models.FRICTION_MODELS]
    assert not any(hasattr(c, "search_space") for c in fl.models.FRICTION_MODELS)
    with pytest.raises(fl.InputError, match="invalid model = 'karnopp': no identification search space"):
        search_space("karnopp", 1, {}, None, None, None)
