"""The model family from Python: every model validated with named errors, in parameter files,
simulated force-driven, under prescribed motion, in closed loop and in batches; identified from
data; and compared, the true model ranked first."""
import json
import re

import numpy as np
import pandas as pd
import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.io import load_plant, plant_from_dict, plant_to_dict, write_csv

CURVE = fl.ExponentialStribeck(coulomb_n=1.0, static_n=1.5, stribeck_velocity_m_per_s=1e-3, shape=2.0)
MODELS = [fl.GMS.paper(), fl.LuGre.benchmark(), fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=1.0),
          fl.ElastoPlastic(1e5, 316.2, 0.4, 5e-6, CURVE), fl.MaxwellSlip([1e4, 5e3], [0.2, 0.3]),
          fl.StaticFriction(stribeck=CURVE, viscous_n_s_per_m=0.4)]
GMS_TRUE = fl.GMS([2e4, 8e3, 3e3], [0.5, 0.3, 0.2], 60.0, fl.ExponentialStribeck(0.5, 1.4, 2e-3, 1.3))


@pytest.mark.parametrize("make, field", [
    (lambda: fl.LuGre(0.0, 1.0, 0.0, CURVE), "sigma0_n_per_m"),
    (lambda: fl.LuGre(1e5, -1.0, 0.0, CURVE), "sigma1_n_s_per_m"),
    (lambda: fl.LuGre(1e5, 1.0, 0.0, CURVE, micro_damping_velocity_m_per_s=0.0), "micro_damping_velocity_m_per_s"),
    (lambda: fl.Dahl(1e5, float("nan")), "coulomb_n"),
    (lambda: fl.ElastoPlastic(1e5, 1.0, 0.0, 1e-5, CURVE), "breakaway_deflection_m"),
    (lambda: fl.MaxwellSlip([1e4, 1e4], [0.1]), "thresholds_n"),
    (lambda: fl.MaxwellSlip([1e4, -1.0], [0.1, 0.1]), "stiffness_n_per_m[1]"),
    (lambda: fl.ExponentialStribeck(1.0, 0.5, 1e-3, 2.0), "static_n"),
    (lambda: fl.StaticFriction(stribeck=CURVE, viscous_n_s_per_m=-0.1), "viscous_n_s_per_m"),
])
def test_bad_parameters_are_named(make, field):
    with pytest.raises(fl.ParameterError, match="invalid " + re.escape(field)):
        make()


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
def test_every_model_round_trips_through_a_parameter_file_and_simulates(model, tmp_path):
    plant = fl.Plant(mass_kg=1.3, friction=model)
    assert plant_from_dict(plant_to_dict(plant)) == plant
    path = tmp_path / "p.json"
    path.write_text(json.dumps(plant_to_dict(plant)))
    assert load_plant(path) == plant
    force = tmp_path / "f.csv"
    force.write_text("t,u\n0,1.6\n0.5,-1.6\n1.0,0\n1.5,0\n")
    out = tmp_path / "o.csv"
    assert main(["simulate", "--force", str(force), "--params", str(path), "--out", str(out)]) == 0
    header = out.read_text().splitlines()[0].split(",")
    assert header[:5] == ["t", "x", "v", "u", "friction"]
    states = {"gms": ["F_1", "F_2", "F_3", "F_4"], "maxwell-slip": ["F_1", "F_2"], "static": ["stuck"]}.get(
        model.kind, ["z"])
    assert header[5:5 + len(states)] == states


def test_an_unknown_model_lists_the_known_ones():
    with pytest.raises(fl.InputError) as e:
        plant_from_dict({"friction": {"model": "karnopp"}})
    assert all(f"'{m}'" in str(e.value) for m in ("gms", "lugre", "dahl", "elasto-plastic", "maxwell-slip", "static"))
    with pytest.raises(fl.InputError, match="needs 'coulomb_n'"):
        plant_from_dict({"friction": {"model": "dahl", "sigma0_n_per_m": 1e5}})
    with pytest.raises(fl.InputError, match="needs 'stribeck'"):
        plant_from_dict({"friction": {"model": "lugre", "sigma0_n_per_m": 1e5, "sigma1_n_s_per_m": 1.0}})


@pytest.mark.parametrize("model", MODELS[1:], ids=lambda m: m.kind)
def test_every_model_is_a_plant_in_closed_loop_and_in_batches(model):
    plant = fl.Plant(1.0, model)
    for c in (fl.PID.paper_pid(), fl.ModelBased.from_plant(plant), fl.Oracle()):
        r = fl.track(plant, c, fl.Triangle(), t_end_s=1.0, record_every=10)
        assert np.all(np.isfinite(r.x)) and r.rms() < 1e-3
    # the model-based compensator with the true model tracks far better than PID
    pid = fl.track(plant, fl.PID.paper_pid(), fl.Triangle(), t_end_s=2.0).rms_second_half()
    mb = fl.track(plant, fl.ModelBased.from_plant(plant), fl.Triangle(), t_end_s=2.0).rms_second_half()
    assert mb < pid / 10, (mb, pid)
    runs = fl.simulate_batch([plant, fl.Plant.paper()], fl.ForceProfile([0, 0.2, 0.4], [1.6, -1.6, 0.0]))
    alone = fl.simulate(plant, fl.ForceProfile([0, 0.2, 0.4], [1.6, -1.6, 0.0]))
    assert np.array_equal(runs[0].x, alone.x) and runs[0].state_names == alone.state_names
    t = np.linspace(0, 1, 501)
    m = fl.simulate_motion(model, t, 1e-4 * np.sin(2 * np.pi * t))
    assert m.friction.shape == t.shape and np.all(np.isfinite(m.friction))


def _data(model, seed, x_fn, T=2.0, fs=2000, noise=0.01):
    rng = np.random.default_rng(seed)
    t = np.arange(int(T * fs) + 1) / fs
    x = x_fn(t)
    f = fl.simulate_motion(model, t, x).friction
    return t, x + rng.normal(0, 2e-7, len(t)), f + rng.normal(0, noise * np.ptp(f), len(t))


TRAIN = lambda t: 2e-3 * np.sin(2 * np.pi * 0.5 * t) + 2e-5 * np.sin(2 * np.pi * 3 * t)  # noqa: E731
HELD = lambda t: 1.5e-3 * np.sin(2 * np.pi * 0.8 * t + 0.3) + 3e-5 * np.sin(2 * np.pi * 5 * t + 1)  # noqa: E731


def test_each_bristle_model_is_identified_from_its_own_data():
    for true in (fl.LuGre.benchmark(), fl.ElastoPlastic(1e5, 316.2, 0.4, 5e-6, CURVE), fl.Dahl(5e4, 0.9)):
        train, held = _data(true, 1, TRAIN), _data(true, 2, HELD)
        r = fl.identify_model(*train, model=true.kind, heldout=held)
        # at the noise level (1% of the force range)
        assert r.heldout_normalised_rms_error < 0.0115, (true.kind, r)
        assert r.model.kind == true.kind


def _write(path, data):
    t, x, f = data
    write_csv(path, {"t": t, "x": x, "friction": f})


@pytest.mark.parametrize("true, first", [(GMS_TRUE, "gms-3"), (fl.LuGre.benchmark(), "lugre")],
                         ids=["gms-data", "lugre-data"])
def test_compare_models_ranks_the_true_model_first(true, first, tmp_path):
    _write(tmp_path / "train.csv", _data(true, 1, TRAIN))
    _write(tmp_path / "val.csv", _data(true, 2, HELD))
    out = tmp_path / "cmp"
    assert main(["compare-models", "--data", str(tmp_path / "train.csv"), "--heldout", str(tmp_path / "val.csv"),
                 "--out", str(out), "--blocks", "1-3"]) == 0
    table = pd.read_csv(out / "models.csv")
    assert list(table.columns) == ["model", "parameters", "fit_nrms", "heldout_nrms", "seconds"]
    assert len(table) == 3 + 3 + 4 and table["heldout_nrms"].is_monotonic_increasing
    assert table["model"][0] == first, table
    # a clear margin over the next model of another kind (measured: 1.4x to 1.5x)
    other = table[~table["model"].str.startswith(first.split("-")[0])]
    assert other["heldout_nrms"].iloc[0] > 1.2 * table["heldout_nrms"][0], table
    assert (out / "heldout.png").stat().st_size > 0 and "First: **" in (out / "models.md").read_text()
    assert sorted(p.stem for p in (out / "heldout").glob("*.png")) == sorted(table["model"])
    # the winner's parameter file drives the model-based compensator
    params = out / "params" / f"{first}.json"
    assert load_plant(params).friction.kind == true.kind
    assert main(["track", "--controller", "model-based", "--friction-params", str(params), "--reference",
                 "triangle", "--t-end", "0.5", "--out", str(tmp_path / "trk.csv")]) == 0


def test_identify_cli_fits_other_models_and_refuses_what_it_cannot(tmp_path):
    _write(tmp_path / "d.csv", _data(fl.LuGre.benchmark(), 1, TRAIN))
    out = tmp_path / "p.json"
    assert main(["identify", "--data", str(tmp_path / "d.csv"), "--model", "lugre", "--out", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["friction"]["model"] == "lugre" and d["fit"]["normalised_rms_error"] < 0.012
    assert load_plant(out).friction.kind == "lugre"
    assert main(["identify", "--data", str(tmp_path / "d.csv"), "--model", "gms", "--out", str(out)]) == 2
    assert main(["identify", "--data", str(tmp_path / "d.csv"), "--model", "dahl", "--method", "pso",
                 "--out", str(out)]) == 2


def test_the_static_model_holds_a_force_below_stiction_in_closed_loop_and_open_loop():
    plant = fl.Plant(1.0, fl.StaticFriction(stribeck=CURVE))
    held = fl.simulate(plant, fl.ForceProfile([0.0, 0.5, 1.0], [1.49, -1.49, 0.0]))
    assert np.all(held.x == 0.0) and held.friction.tolist() == [1.49, -1.49, 0.0]
    # Coulomb alone (F_S = F_C = 1 N): 2 N for 1 s accelerates it at 1 m/s², then it decelerates at
    # 1 m/s² and stops at t = 2 s, x = 1 m, for good
    coulomb = fl.Plant(1.0, fl.StaticFriction(stribeck=fl.ExponentialStribeck(1.0, 1.0, 1e-3, 2.0)))
    r = fl.simulate(coulomb, fl.ForceProfile([0.0, 1.0, 3.0], [2.0, 0.0, 0.0]), log_switches=4)
    assert r.switches.kind.tolist() == ["breakaway", "stick"] and r.v[-1] == pytest.approx(0.0, abs=1e-12)
    assert r.switches.time[1] == pytest.approx(2.0, rel=1e-12) and r.x[-1] == pytest.approx(1.0, rel=1e-12)


def test_the_lugre_observer_compensates_a_lugre_plant_and_its_gain_helps():
    plant = fl.Plant(1.0, fl.LuGre.benchmark())
    pid = fl.track(plant, fl.PID.paper_pid(), fl.Triangle(), t_end_s=2.0).rms_second_half()
    open_loop = fl.track(plant, fl.LuGreObserver.from_plant(plant, observer_gain_per_s=0.0), fl.Triangle(),
                         t_end_s=2.0).rms_second_half()
    observer = fl.track(plant, fl.LuGreObserver.from_plant(plant), fl.Triangle(), t_end_s=2.0).rms_second_half()
    # measured: PID 1.5e-5 m, k = 0 3.6e-8 m, k = 1000 1/s 2.5e-9 m
    assert observer < open_loop / 5 < pid / 100, (observer, open_loop, pid)
    with pytest.raises(TypeError, match="runs a frictionlab.LuGre"):
        fl.LuGreObserver(fl.GMS.paper())
    with pytest.raises(fl.ParameterError, match="observer_gain_per_s"):
        fl.LuGreObserver(fl.LuGre.benchmark(), observer_gain_per_s=-1.0)


def test_track_runs_the_lugre_observer_from_a_parameter_file(tmp_path, capsys):
    params = tmp_path / "lugre.json"
    params.write_text(json.dumps(plant_to_dict(fl.Plant(1.0, fl.LuGre.benchmark()))))
    out = tmp_path / "o.csv"
    assert main(["track", "--controller", "lugre-observer", "--params", str(params), "--reference", "triangle",
                 "--t-end", "0.5", "--observer-gain", "2000", "--out", str(out)]) == 0
    # on the GMS plant it needs a LuGre model to run
    assert main(["track", "--controller", "lugre-observer", "--reference", "triangle", "--out", str(out)]) == 2
    assert "needs a LuGre model" in capsys.readouterr().err
    assert main(["track", "--controller", "lugre-observer", "--friction-params", str(params), "--reference",
                 "triangle", "--t-end", "0.5", "--out", str(out)]) == 0
    assert main(["track", "--controller", "pid", "--observer-gain", "5", "--reference", "triangle",
                 "--out", str(out)]) == 2


def test_the_static_model_under_a_pulled_spring_sticks_until_the_spring_reaches_stiction():
    plant = fl.Plant(1.0, fl.StaticFriction(stribeck=CURVE))
    r = fl.simulate_feedback(plant, kp=2.0, target_speed_m_per_s=0.1, t_end_s=20.0, record_every=10)
    # the spring force 2 (0.1 t - x) reaches F_S = 1.5 N at t = 7.5 s; until then x = 0 exactly
    before = r.time < 7.5 - 1e-9
    assert np.all(r.x[before] == 0.0) and np.all(r.friction[before] == pytest.approx(0.2 * r.time[before]))
    assert r.x[-1] > 0.5 and np.any(r.sticking[0][r.time > 10.0])  # it slides, and sticks again


def test_a_sweep_runs_a_lugre_plant_with_its_own_axes_and_refuses_another_models(tmp_path):
    from frictionlab.studies.sweep import run_sweep

    params = tmp_path / "lugre.json"
    params.write_text(json.dumps(plant_to_dict(fl.Plant(1.0, fl.LuGre.benchmark()))))
    base = f"""[base]
controller = "lugre-observer"
params = "{params}"
reference = "triangle"
t_end_s = 0.5
metrics_from_s = 0.25
seed = 0

[sweep]
samples = 4

[[axis]]
parameter = "friction.sigma0_n_per_m"
distribution = "uniform"
low = 0.8
high = 1.2
relative = true
"""
    cfg = tmp_path / "s.toml"
    cfg.write_text(base)
    results = run_sweep(cfg, tmp_path / "out", workers=1)
    table = pd.read_csv(tmp_path / "out" / "results.csv")
    assert len(table) == 4 and table["rms_error_m"].notna().all() and (table["rms_error_m"] < 1e-6).all()
    cfg.write_text(base.replace("friction.sigma0_n_per_m", "friction.c_n_per_s"))
    with pytest.raises(fl.InputError, match="friction.c_n_per_s does not apply to a lugre model"):
        run_sweep(cfg, tmp_path / "out2", workers=1)
    assert results.name == "results.csv"


@pytest.mark.parametrize("name, kind", [("lugre-1995", "lugre"), ("lugre-dissipative", "lugre"), ("dahl", "dahl"),
                                        ("elasto-plastic", "elasto-plastic"), ("maxwell-slip", "maxwell-slip"),
                                        ("static", "static")])
def test_the_example_parameter_files_load_and_run(name, kind):
    from pathlib import Path

    plant = load_plant(Path(__file__).parent.parent / "examples" / "params" / f"{name}.toml")
    assert plant.friction.kind == kind
    r = fl.track(plant, fl.PID.paper_pid(), fl.Triangle(), t_end_s=0.5, record_every=10)
    assert np.all(np.isfinite(r.x))
    if name == "lugre-1995":
        assert plant.friction == fl.LuGre.benchmark()
