"""The FMUs (crates/frictionlab-fmu, frictionlab.io.fmu), checked by FMPy, the reference importer: the
description validates for every model and kind, FMPy's simulation is `simulate`'s and
`simulate_motion`'s, a PD closed in Python around the plant FMU is `track`'s, and bad values come
back as fmi2Error with a logged message."""
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.io import load_plant

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / "examples" / "params"
MODELS = {
    "gms": None,  # the paper's plant
    "lugre": PARAMS / "lugre-1995.toml",
    "lugre-dissipative": PARAMS / "lugre-dissipative.toml",
    "dahl": PARAMS / "dahl.toml",
    "elasto-plastic": PARAMS / "elasto-plastic.toml",
    "maxwell-slip": PARAMS / "maxwell-slip.toml",
    "static": PARAMS / "static.toml",
}


@pytest.fixture(scope="module", autouse=True)
def binary():
    """The FMU binary of this checkout, built in release as the set-up builds it (and exported from
    here, not from a copy an earlier set-up left beside the package)."""
    if shutil.which("cargo") is None:
        return fl.fmu.fmu_binary()
    subprocess.run(["cargo", "build", "-p", "frictionlab-fmu", "--release", "--locked", "--quiet"], cwd=ROOT,
                   check=True, timeout=1800)
    built = ROOT / "target" / "release" / "libfrictionlab_fmu.so"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("FRICTIONLAB_FMU_BINARY", str(built))
        yield built


def _plant(name):
    return fl.Plant.paper() if MODELS[name] is None else load_plant(MODELS[name])


@pytest.mark.parametrize("kind", ["plant", "friction"])
@pytest.mark.parametrize("name", sorted(MODELS))
def test_every_fmu_validates(binary, tmp_path, name, kind):
    path = fl.export_fmu(_plant(name), kind=kind, out=tmp_path / f"{name}.fmu")
    assert validate_fmu(str(path)) == []
    md = fmpy.read_model_description(str(path))
    names = [v.name for v in md.modelVariables]
    assert names[0] == ("u" if kind == "plant" else "v")
    # every parameter of the model is a parameter of the FMU, with its unit and start value
    plant = _plant(name)
    params = {v.name: v for v in md.modelVariables if v.causality == "parameter"}
    for p in plant.friction.parameters():
        value = getattr(plant.friction, p.name)
        if p.shape == "scalar" and value is not None:
            assert float(params[p.name].start) == pytest.approx(value, rel=0, abs=0), p.name
            assert (params[p.name].unit or "1") == p.unit or p.unit == "1" and params[p.name].unit is None
    if kind == "plant":
        assert float(params["mass_kg"].start) == plant.mass_kg and params["mass_kg"].unit == "kg"


def _held_input(t, u, name):
    """FMPy's input signal for a value held over each communication step: every time twice."""
    tt = np.repeat(t, 2)[1:]
    uu = np.repeat(u, 2)[:-1]
    return np.array(list(zip(tt, uu)), dtype=[("time", float), (name, float)])


@pytest.mark.parametrize("name", ["gms", "lugre"])
def test_fmpy_simulates_what_simulate_does(binary, tmp_path, name):
    plant = _plant(name)
    path = fl.export_fmu(plant, out=tmp_path / "p.fmu")
    h, stop = 1e-3, 0.5
    t = np.arange(0.0, stop + h / 2, h)
    u = 1.2 * np.sin(2 * np.pi * 2 * t) + 0.3 * np.sign(np.sin(2 * np.pi * 7 * t))
    res = fmpy.simulate_fmu(str(path), stop_time=stop, step_size=h, output_interval=h,
                            input=_held_input(t, u, "u"), output=["x", "v", "friction"])
    ref = fl.simulate(plant, (t, u), dt_s=1e-4)
    assert len(res) == len(ref.time) and np.allclose(res["time"], ref.time, rtol=0, atol=1e-12)
    assert np.max(np.abs(ref.x)) > 1e-4  # it moves, sticks and reverses
    # measured: 0.0 for both (the FMU steps simulate's own integrator over simulate's grid)
    assert np.max(np.abs(res["x"] - ref.x)) <= 1e-12
    assert np.max(np.abs(res["v"] - ref.v)) <= 1e-9


TERMS = fl.Terms(offset_n=-0.05, viscous_asymmetry_n_s_per_m=2.0, map_period_m=2e-4, map_cos_n=(0.02, 0.0),
                 map_sin_n=(0.0, 0.01), drift_amplitude=-0.3, drift_time_constant_s=0.1)


#: the same with the map as a periodic table of 48 points (the core's Catmull-Rom cubic)
TABLE_TERMS = fl.Terms(offset_n=-0.05, map_period_m=2e-4,
                       map_table_n=tuple(0.02 * np.cos(np.arange(48) * 2 * np.pi / 48) ** 3),
                       drift_amplitude=-0.3, drift_time_constant_s=0.1)


@pytest.mark.parametrize("name, terms", [("gms", "series"), ("lugre", "series"), ("gms", "table")])
def test_the_terms_travel_with_the_model(binary, tmp_path, name, terms):
    """Where and when: the offset, the viscous asymmetry, a position map (a series or a table) and a
    drift around the model."""
    base = _plant(name)
    plant = fl.Plant(base.mass_kg, fl.WithTerms(base.friction, TERMS if terms == "series" else TABLE_TERMS))
    path = fl.export_fmu(plant, out=tmp_path / "p.fmu")
    assert validate_fmu(str(path)) == []
    names = {v.name for v in fmpy.read_model_description(str(path)).modelVariables}
    mapped = "terms.map_cos_n[2]" if terms == "series" else "terms.map_table_n[48]"
    assert {"terms.offset_n", mapped, "terms.drift_amplitude", "terms_x", "terms_t"} <= names
    h, stop = 1e-3, 0.4
    t = np.arange(0.0, stop + h / 2, h)
    u = 1.5 * np.sin(2 * np.pi * 3 * t)
    res = fmpy.simulate_fmu(str(path), stop_time=stop, step_size=h, output_interval=h,
                            input=_held_input(t, u, "u"), output=["x", "friction"])
    ref = fl.simulate(plant, (t, u), dt_s=1e-4)
    assert np.max(np.abs(res["x"] - ref.x)) <= 1e-12
    assert np.max(np.abs(res["friction"] - ref.friction)) <= 1e-9
    # and they matter
    plain = fl.simulate(base, (t, u), dt_s=1e-4)
    assert np.max(np.abs(plain.x - ref.x)) > 1e-5


def test_the_friction_element_is_simulate_motion(binary, tmp_path):
    plant = fl.Plant.paper()
    path = fl.export_fmu(plant, kind="friction", out=tmp_path / "f.fmu")
    h = 1e-4
    t = np.arange(0.0, 0.2 + h / 2, h)
    # reversals, none exactly on a sample: there the sign of a velocity of 1e-19 m/s (the FMU's held
    # value against simulate_motion's difference of positions) would decide a block's mode
    v = 2e-3 * np.sin(2 * np.pi * 10 * t + 0.3)
    res = fmpy.simulate_fmu(str(path), stop_time=0.2, step_size=h, output_interval=h, input=_held_input(t, v, "v"),
                            output=["friction", "x", "F_1"])
    x = np.concatenate([[0.0], np.cumsum(v[:-1] * h)])
    ref = fl.simulate_motion(plant.friction, t, x)
    assert np.max(np.abs(res["x"] - x)) <= 1e-15
    assert np.max(np.abs(res["friction"] - ref.friction)) <= 1e-12 * np.abs(ref.friction).max()
    assert np.max(np.abs(res["F_1"] - ref.block_forces[0])) <= 1e-12


class _Fmu:
    """An instance through FMPy's low-level API, its log kept."""

    def __init__(self, path, tmp_path, name="a"):
        md = fmpy.read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        unzipped = fmpy.extract(str(path), str(tmp_path / f"unzipped-{name}"))
        self.log = []
        self._logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: self.log.append(msg.decode()))
        cb = fmi2CallbackFunctions()
        cb.logger = self._logger
        self.f = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="frictionlab_fmu", instanceName=name)
        self.f.instantiate(callbacks=cb)
        self.f.setupExperiment(startTime=0.0)
        self.f.enterInitializationMode()

    def set(self, name, value):
        self.f.setReal([self.vr[name]], [value])

    def get(self, *names):
        return self.f.getReal([self.vr[n] for n in names])


def test_a_pd_around_the_plant_fmu_is_track(binary, tmp_path):
    plant = fl.Plant.paper()
    path = fl.export_fmu(plant, out=tmp_path / "p.fmu")
    h = 1e-3
    ref = fl.track(plant, fl.PID.paper_pd(), fl.Triangle(), t_end_s=1.0, sample_s=h, dt_s=1e-4)
    m = _Fmu(path, tmp_path)
    m.f.exitInitializationMode()
    xs, us = [], []
    for k in range(len(ref.time) - 1):
        x, v = m.get("x", "v")
        u = 4e4 * (ref.x_ref[k] - x) + 200.0 * (ref.v_ref[k] - v)
        xs.append(x)
        us.append(u)
        m.set("u", u)
        m.f.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
    xs.append(m.get("x")[0])
    m.f.terminate()
    m.f.freeInstance()
    # measured: 0.0 (the same integrator, the same force held over each sample)
    assert np.max(np.abs(np.array(xs) - ref.x)) <= 1e-12
    assert np.max(np.abs(np.array(us) - ref.u_command[:-1])) <= 1e-6


def test_bad_values_are_fmi2_errors_with_their_message(binary, tmp_path):
    path = fl.export_fmu(fl.Plant.paper(), out=tmp_path / "p.fmu")
    m = _Fmu(path, tmp_path)
    with pytest.raises(FMICallException, match="status 3"):
        m.set("stiffness_n_per_m[2]", -5.0)
    assert m.log[-1] == "invalid stiffness_n_per_m[2] = -5: it must be a finite number >= 0"
    with pytest.raises(FMICallException, match="status 3"):
        m.set("c_n_per_s", float("nan"))
    assert "invalid c_n_per_s = NaN" in m.log[-1]
    # a constraint between values fails where the values are complete: at the end of initialisation
    m.set("alpha[1]", 0.5)
    with pytest.raises(FMICallException, match="status 3"):
        m.f.exitInitializationMode()
    assert "alpha" in m.log[-1] and "1.25" in m.log[-1], m.log[-1]
    with pytest.raises(FMICallException, match="status 3"):
        m.f.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    assert "after an error" in m.log[-1]

    m = _Fmu(path, tmp_path, "b")
    m.set("stribeck.static_n", 0.1)  # below F_C = 0.2
    with pytest.raises(FMICallException, match="status 3"):
        m.f.exitInitializationMode()
    assert "static_n" in m.log[-1], m.log[-1]

    lugre = load_plant(PARAMS / "lugre-1995.toml")
    m = _Fmu(fl.export_fmu(lugre, out=tmp_path / "l.fmu"), tmp_path, "c")
    m.f.exitInitializationMode()
    with pytest.raises(FMICallException, match="status 3"):
        m.set("sigma0_n_per_m", 1.0)
    assert "cannot be set after initialisation" in m.log[-1]


def test_a_run_that_blows_up_says_when(binary, tmp_path):
    m = _Fmu(fl.export_fmu(fl.Plant.paper(), out=tmp_path / "p.fmu"), tmp_path)
    m.f.exitInitializationMode()
    m.set("u", 1e308)
    t = 0.0
    with pytest.raises(FMICallException, match="status 3"):
        for _ in range(100):
            m.f.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
            t += 1e-3
    assert "t = " in m.log[-1], m.log[-1]


def test_two_instances_do_not_share_state_and_a_state_comes_back(binary, tmp_path):
    path = fl.export_fmu(fl.Plant.paper(), out=tmp_path / "p.fmu")
    a, b = _Fmu(path, tmp_path, "a"), _Fmu(path, tmp_path, "b")
    b.set("mass_kg", 2.0)
    for m in (a, b):
        m.f.exitInitializationMode()
        m.set("u", 1.5)
    for k in range(50):
        a.f.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        b.f.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
    ref1 = fl.simulate(fl.Plant.paper(), 1.5, t_end_s=0.05)
    ref2 = fl.simulate(fl.Plant(2.0, fl.GMS.paper()), 1.5, t_end_s=0.05)
    assert a.get("x")[0] == pytest.approx(ref1.x[-1], abs=1e-12)
    assert b.get("x")[0] == pytest.approx(ref2.x[-1], abs=1e-12)
    # a state saved, the run continued, the state set: the continuation is the same
    s = a.f.getFMUstate()
    for k in range(50, 80):
        a.f.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
    first = a.get("x", "v", "F_1")
    a.f.setFMUstate(s)
    assert a.get("x")[0] == pytest.approx(ref1.x[-1], abs=1e-12)
    for k in range(50, 80):
        a.f.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
    assert np.allclose(a.get("x", "v", "F_1"), first, rtol=0, atol=1e-12)
    a.f.freeFMUstate(s)


def test_the_command_line_exports_and_refuses(binary, tmp_path, capsys):
    out = tmp_path / "lugre.fmu"
    assert main(["fmu", "--params", str(PARAMS / "lugre-1995.toml"), "--kind", "friction", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    assert validate_fmu(str(out)) == []
    assert main(["fmu", "--kind", "plant", "--out", str(tmp_path / "x.zip")]) == 2
    assert "ends in .fmu" in capsys.readouterr().err
    p = tmp_path / "t.toml"
    p.write_text('[friction]\nmodel = "gms"\n[friction.stribeck]\nkind = "polynomial"\ncoefficients = [0.9, -500.0]\n')
    assert main(["fmu", "--params", str(p), "--out", str(tmp_path / "t.fmu")]) == 2
    assert "only the exponential Stribeck curve" in capsys.readouterr().err


def test_the_gms_integrator_options_are_parameters(binary, tmp_path):
    """simulate's GMS options (the local Stribeck series, composed runs) as Boolean parameters: off,
    the run agrees with the default one to round-off, as the integrator's own tests have it."""
    plant = fl.Plant.paper()
    path = fl.export_fmu(plant, out=tmp_path / "p.fmu")
    md = fmpy.read_model_description(str(path))
    opts = {v.name: v for v in md.modelVariables if v.type == "Boolean"}
    assert set(opts) == {"gms.stribeck_series", "gms.composed_runs"}
    assert all(v.start in (True, "true") for v in opts.values())
    h, stop = 1e-3, 0.3
    t = np.arange(0.0, stop + h / 2, h)
    u = 1.2 * np.sin(2 * np.pi * 3 * t)
    kw = dict(stop_time=stop, step_size=h, output_interval=h, input=_held_input(t, u, "u"), output=["x"])
    on = fmpy.simulate_fmu(str(path), **kw)
    off = fmpy.simulate_fmu(str(path), start_values={"gms.stribeck_series": False, "gms.composed_runs": False}, **kw)
    d = np.max(np.abs(on["x"] - off["x"]))
    assert 0.0 < d <= 1e-12, d  # different arithmetic, the same run


_SPECIAL = st.sampled_from([float("nan"), float("inf"), -float("inf"), 0.0, -0.0, 1e308, -1e308, 5e-324, -1.0])
_VALUE = st.one_of(st.floats(-3, 3).map(lambda e: 10.0 ** e), st.floats(-3, 3).map(lambda e: -10.0 ** e), _SPECIAL)
_FUZZED = {"statuses": {}, "calls": 0}


def _called(fn, *args, **kw):
    """One FMI call: ok, or an FMICallException with discard or error; never fatal, never a crash."""
    _FUZZED["calls"] += 1
    try:
        fn(*args, **kw)
        status = 0
    except FMICallException as e:
        status = e.status
    _FUZZED["statuses"][status] = _FUZZED["statuses"].get(status, 0) + 1
    assert status in (0, 2, 3), f"{fn.__name__}: status {status}"
    return status


@pytest.mark.parametrize("name", sorted(MODELS))
def test_fuzzed_parameters_and_steps_are_statuses_never_a_crash(binary, tmp_path_factory, name):
    """The FMU's boundary under generated input (issue 37, item 8): every real parameter set to a value
    near 1, of either sign, or special (NaN, ±∞, ±0, the extremes, a subnormal), then steps of
    generated sizes (zero, negative, NaN, huge among them) under generated forces. Each call returns
    ok, discard or error, never fatal (a caught panic) and never a crash; a refused value or step size
    leaves the instance as it was, and after an error of the model every step is an error. The same harness at a larger size: `FUZZ_EXAMPLES=2000 pytest tests/test_fmu.py -k fuzzed`."""
    tmp = tmp_path_factory.mktemp(f"fuzz-{name}")
    path = fl.export_fmu(_plant(name), out=tmp / f"{name}.fmu")
    md = fmpy.read_model_description(str(path))
    reals = [v for v in md.modelVariables if v.type == "Real" and v.causality == "parameter"]
    unzipped = fmpy.extract(str(path), str(tmp / "unzipped"))
    count = [0]

    @settings(max_examples=int(os.environ.get("FUZZ_EXAMPLES", "25")), deadline=None)
    @given(values=st.lists(st.tuples(st.integers(0, max(len(reals) - 1, 0)), _VALUE), max_size=4),
           steps=st.lists(st.tuples(st.one_of(st.floats(-4, -1).map(lambda e: 10.0 ** e), _SPECIAL),
                                    st.one_of(st.floats(-2, 2), _SPECIAL)), min_size=1, max_size=12))
    def run(values, steps):
        count[0] += 1
        f = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="frictionlab_fmu",
                      instanceName=f"fuzz{count[0]}")
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        # a refused value or step size (fmi2Error) leaves the instance as it was; an error of the model
        # (a constraint at the end of initialisation, a run that blows up) is final
        for i, value in values:
            v = reals[i]
            # a multiple of the start value, or the value itself where the start is 0
            start = float(v.start) if v.start not in (None, "") else 0.0
            _called(f.setReal, [v.valueReference], [value * start if start and np.isfinite(value) else value])
        failed = _called(f.exitInitializationMode) == 3
        t = 0.0
        u = [v.valueReference for v in md.modelVariables if v.name in ("u", "v") and v.causality == "input"]
        for h, force in steps:
            _called(f.setReal, u, [force])
            s = _called(f.doStep, currentCommunicationPoint=t, communicationStepSize=h)
            if failed:
                assert s == 3, "a step after the model's error did not fail"
            failed |= s == 3 and h > 0 and np.isfinite(h)
            if s == 0:
                t += h
        if not failed:
            _called(f.terminate)
        f.freeInstance()

    run()
    print(f"{name}: {count[0]} instances, {_FUZZED['calls']} calls so far, statuses {_FUZZED['statuses']}")
