"""Does a model generalise: the folds, the nested starts and the selection rule (identify/validate.py)."""
import math

import numpy as np
import pytest

import frictionlab as fl
from frictionlab import emps
from frictionlab.identify.inverse import identify_inverse
from frictionlab.identify.protocol import protocol
from frictionlab.identify.spaces import GmsSpace, nested_start, search_space, read_off
from frictionlab.identify.validate import fold_rows, guard_rows, select


@pytest.fixture(scope="module")
def data():
    return emps.load()


def test_folds_partition_the_record_and_keep_a_guard_off_the_training_rows(data):
    p = protocol(data)
    n = len(p.decimated_times())
    g = guard_rows(p)
    # the 100 Hz Butterworth and the decimation's Chebyshev ring for tens of ms: a guard of 0.1-1 s here
    assert 10 <= g <= 100
    masks = fold_rows(p, 5)
    scores = np.array([s for _, s in masks])
    assert np.array_equal(scores.sum(axis=0), np.ones(n))           # every sample scored exactly once
    for train, score in masks:
        idx = np.flatnonzero(score)
        assert np.all(np.diff(idx) == 1)                             # a contiguous segment
        near = np.zeros(n, dtype=bool)
        near[max(idx[0] - g, 0):idx[-1] + g + 1] = True
        assert not np.any(train & near) and np.all(train | near)     # trained on everything but segment and guard
    with pytest.raises(fl.InputError, match="invalid folds = 1"):
        fold_rows(p, 1)
    with pytest.raises(fl.InputError, match="allow at most"):
        fold_rows(p, n)
    short = emps.EmpsData(t=data.t[:1500], x=data.x[:1500], u=data.u[:1500])
    with pytest.raises(fl.InputError, match="too short for folds = 2"):
        fold_rows(protocol(short), 2)


@pytest.mark.parametrize("kind", ["gms", "maxwell-slip"])
def test_a_nested_start_is_the_smaller_model_exactly(kind):
    t = np.linspace(0, 2, 4001)
    x = 2e-3 * np.sin(2 * np.pi * t) + 5e-4 * np.sin(7 * np.pi * t)
    if kind == "gms":
        small = fl.GMS(stiffness_n_per_m=[8e4, 2e4], alpha=[0.7, 0.3], c_n_per_s=40.0,
                       stribeck=fl.ExponentialStribeck(coulomb_n=1.0, static_n=1.5, stribeck_velocity_m_per_s=3e-3,
                                                       shape=1.2))
    else:
        small = fl.MaxwellSlip(stiffness_n_per_m=[8e4, 2e4], thresholds_n=[0.6, 0.4])
    f = fl.simulate_motion(small, t, x).friction
    space = search_space(kind, 3, read_off(t, x, f), t, x, f)
    q = nested_start(space, small)
    assert np.all(q >= space.lo) and np.all(q <= space.hi)
    big = space.model(q)
    g = fl.simulate_motion(big, t, x).friction
    assert np.max(np.abs(g - f)) <= 1e-9 * np.max(np.abs(f))
    with pytest.raises(fl.InputError, match="one element fewer"):
        nested_start(search_space(kind, 4, read_off(t, x, f), t, x, f), small)


def test_gms_with_one_block_more_never_fits_worse(data):
    # with the smaller model's optimum as one of its starts (split exactly), least squares can only go down
    one = identify_inverse(data, model="gms", blocks=1, terms=("viscous", "offset"), max_nfev=4)
    two = identify_inverse(data, model="gms", blocks=2, terms=("viscous", "offset"), max_nfev=4,
                           starts=[one.plant.friction])
    assert two.relerr_percent <= one.relerr_percent + 1e-9


def test_the_one_standard_error_rule_takes_the_simplest_model_near_the_best():
    rows = [{"model": "big", "parameters": 20, "cv_mean": 2.60, "cv_se": 0.10, "flags": ""},
            {"model": "mid", "parameters": 16, "cv_mean": 2.68, "cv_se": 0.05, "flags": ""},
            {"model": "small", "parameters": 12, "cv_mean": 2.75, "cv_se": 0.05, "flags": ""},
            {"model": "shaky", "parameters": 8, "cv_mean": 2.55, "cv_se": 0.05, "flags": "F_C not pinned down"}]
    s = select(rows)
    # the flagged model is left out; the best is "big" (2.60 + 0.10 = 2.70), within it "mid" has the fewest
    assert s["model"] == "mid" and s["best_cv"] == "big" and math.isclose(s["threshold"], 2.70)
    assert "shaky" in s["rule"] and s["runner_up"] == "big"
    # every row flagged: the rule runs over all of them
    assert select([dict(r, flags="x") for r in rows])["model"] == "shaky"


def test_the_prediction_band_holds_95_percent_of_noisy_samples():
    # a static model under a motion that never reverses (the static model's sgn(v) would put a spike at
    # every reversal that no filter aligns), at 1 kHz, its measured force with white noise of a known
    # level: the band fitted on one realisation holds about 95% of another's samples
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 20.0, 1e-3)
    x = 0.02 * t + 0.002 * np.sin(2 * np.pi * 1.3 * t + 1.0) + 0.001 * np.sin(2 * np.pi * 0.37 * t)
    plant = fl.Plant(mass_kg=2.0, friction=fl.StaticFriction(
        stribeck=fl.ExponentialStribeck(coulomb_n=1.0, static_n=1.4, stribeck_velocity_m_per_s=0.01, shape=1.0),
        viscous_n_s_per_m=5.0))
    F = fl.simulate_motion(plant.friction, t, x).friction
    a = np.gradient(np.gradient(x, t), t)
    sigma = 0.05

    def record():
        return emps.EmpsData(t=t, x=x, u=plant.mass_kg * a + F + sigma * rng.standard_normal(len(t)))

    fit = identify_inverse(record(), model="static", terms=("viscous",))
    assert fit.band["residual_std_n"] == pytest.approx(sigma, rel=0.1)
    p = fl.predict_force(fit.plant, (second := record()), band=fit.band)
    u = second.u[p.first_row:]
    inside = np.mean((u >= p.u_lo) & (u <= p.u_hi))
    assert 0.93 <= inside <= 0.97, inside


def test_bad_inputs_of_the_new_options_are_named(data, tmp_path, capsys):
    from frictionlab.cli import main

    short = emps.EmpsData(t=data.t[:4000], x=data.x[:4000], u=data.u[:4000])
    rotary = emps.EmpsData(t=data.t[:4000], x=data.x[:4000], u=data.u[:4000], axis="rotary")
    with pytest.raises(fl.InputError, match="records of different axes"):
        identify_inverse([short, rotary], model="static")
    with pytest.raises(fl.InputError, match=r"0 < low < high"):
        identify_inverse(short, model="gms", blocks=1, bounds={"c_n_per_s": (-1.0, 10.0)})
    with pytest.raises(fl.InputError, match="bounded parameters are"):
        identify_inverse(short, model="static", bounds={"c_n_per_s": (1.0, 10.0)})
    with pytest.raises(fl.InputError, match="from 2 to the 2 records"):
        from frictionlab.identify.validate import cross_validate
        cross_validate([short, short], folds=3, model="static")
    csv = tmp_path / "r.csv"
    np.savetxt(csv, np.column_stack([short.t, short.x, short.u]), delimiter=",", header="t,x,u", comments="")
    for extra, match in ((["--bound", "c_n_per_s=5:1"], "0 < low < high"), (["--bound", "c_n_per_s"], "NAME=LOW:HIGH"),
                         (["--folds", "1"], "invalid folds = 1")):
        status = main(["identify", "--data", str(csv), "--model", "gms", "--blocks", "1", "--out",
                       str(tmp_path / "o.json")] + extra)
        assert status == 2 and match in capsys.readouterr().err, extra


def test_a_rotary_parameter_file_names_its_fields_in_rotary_units(tmp_path):
    from frictionlab.io import load_plant, plant_from_dict, plant_to_dict

    plant = fl.Plant(mass_kg=2.5e-4, friction=fl.StaticFriction(
        stribeck=fl.ExponentialStribeck(coulomb_n=0.01, static_n=0.02, stribeck_velocity_m_per_s=0.5, shape=1.0),
        viscous_n_s_per_m=1e-4), axis="rotary")
    d = plant_to_dict(plant)
    assert d["axis"] == "rotary" and d["plant"] == {"inertia_kg_m2": 2.5e-4}
    assert d["friction"]["viscous_n_m_s_per_rad"] == 1e-4
    assert d["friction"]["stribeck"]["stribeck_velocity_rad_per_s"] == 0.5
    back = plant_from_dict(d)
    assert back == plant and back.axis == "rotary" and back.units.mass == "kg·m²"
    # a file that mixes the two is a named error, either way round
    mixed = {"axis": "rotary", "plant": {"mass_kg": 1.0}, "friction": d["friction"]}
    with pytest.raises(fl.InputError, match="'mass_kg' is a linear field in a rotary file"):
        plant_from_dict(mixed)
    with pytest.raises(fl.InputError, match="'inertia_kg_m2' is a rotary field in a linear file"):
        plant_from_dict({"plant": {"inertia_kg_m2": 1.0}})
    toml = tmp_path / "r.toml"
    toml.write_text('axis = "rotary"\n[plant]\ninertia_kg_m2 = 2.5e-4\n[friction]\nmodel = "dahl"\n'
                    'sigma0_n_m_per_rad = 50.0\ncoulomb_n_m = 0.01\n')
    p = load_plant(toml)
    assert p.axis == "rotary" and p.friction.sigma0_n_per_m == 50.0 and p.mass_kg == 2.5e-4


def test_a_rotary_plants_fmu_has_rotary_units(tmp_path):
    import re
    import zipfile

    fmpy = pytest.importorskip("fmpy")
    plant = fl.Plant(mass_kg=2.5e-4, friction=fl.Dahl(sigma0_n_per_m=50.0, coulomb_n=0.01), axis="rotary")
    out = fl.export_fmu(plant, out=tmp_path / "r.fmu")
    xml = zipfile.ZipFile(out).read("modelDescription.xml").decode()
    units = set(re.findall(r'unit="([^"]*)"', xml))
    assert {"rad", "rad/s", "N.m", "kg.m2", "N.m/rad"} <= units and not units & {"m", "N", "kg", "N/m"}
    assert fmpy.simulate_fmu(str(out), stop_time=0.01, start_values={"u": 0.02})["x"][-1] > 0


def test_several_rotary_records_on_uneven_clocks_in_one_fit_from_the_command_line(tmp_path, capsys):
    # three records of one motor (a static model, J = 2e-3 kg m^2), each on its own clock: uniform at
    # 1 kHz, uniform at 0.8 kHz, and a host's jittered polling; one fit, 3 folds (one record each)
    import json

    from frictionlab.cli import main

    rng = np.random.default_rng(3)
    friction = fl.StaticFriction(stribeck=fl.ExponentialStribeck(coulomb_n=0.05, static_n=0.08,
                                                                 stribeck_velocity_m_per_s=0.5, shape=1.0),
                                 viscous_n_s_per_m=2e-3)
    paths = []
    for i, (dt, jitter) in enumerate(((1e-3, 0.0), (1.25e-3, 0.0), (1e-3, 0.08))):
        steps = dt * (1 + jitter * rng.standard_normal(6000).clip(-3, 3))
        t = np.concatenate([[0.0], np.cumsum(steps)])
        x = 3.0 * t + 0.4 * np.sin(2 * np.pi * (0.7 + 0.2 * i) * t)        # rad, never reversing
        v = 3.0 + 0.4 * 2 * np.pi * (0.7 + 0.2 * i) * np.cos(2 * np.pi * (0.7 + 0.2 * i) * t)
        a = -0.4 * (2 * np.pi * (0.7 + 0.2 * i)) ** 2 * np.sin(2 * np.pi * (0.7 + 0.2 * i) * t)
        s = friction.stribeck
        u = 2e-3 * a + s.coulomb_n + (s.static_n - s.coulomb_n) * np.exp(-(v / 0.5)) + 2e-3 * v
        paths.append(tmp_path / f"r{i}.csv")
        np.savetxt(paths[-1], np.column_stack([t, x, u + 1e-4 * rng.standard_normal(len(t))]), delimiter=",",
                   header="t,x,u", comments="")
    out = tmp_path / "motor.json"
    args = ["identify", "--model", "static", "--terms", "viscous", "--axis", "rotary", "--folds", "3", "--out", str(out)]
    for p in paths:
        args += ["--data", str(p)]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "inertia" in text and "kg·m²" in text and "3 records" in text
    d = json.loads(out.read_text())
    assert d["axis"] == "rotary" and d["plant"]["inertia_kg_m2"] == pytest.approx(2e-3, rel=0.02)
    assert "mass_kg" not in out.read_text() and '"coulomb_n"' not in out.read_text()   # rotary names throughout
    assert d["friction"]["stribeck"]["coulomb_n_m"] == pytest.approx(0.05, rel=0.1)
    fit = d["fit"]
    assert fit["protocol"]["records"] == 3 and [r["record"] for r in fit["protocol"]["resampled"]] == [2]
    assert len(fit["cross_validation"]["relerr_percent"]) == 3
    assert fl.io.load_plant(out).axis == "rotary"
    pred = tmp_path / "pred.csv"
    assert main(["predict", "--params", str(out), "--data", str(paths[0]), "--out", str(pred)]) == 0
    assert pred.read_text().splitlines()[0] == "t,u_pred,friction_n,u_lo,u_hi"


def _coulomb_viscous_record(seed=3):
    # a motion that never reverses under Coulomb + viscous friction alone: a Stribeck curve's shape,
    # hump and velocity have nothing to fit, so a static model's curve is not pinned down
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 12.0, 1e-3)
    x = 0.02 * t + 0.002 * np.sin(2 * np.pi * 1.3 * t + 1.0) + 0.001 * np.sin(2 * np.pi * 0.37 * t)
    F = 1.0 + 5.0 * np.gradient(x, t)
    a = np.gradient(np.gradient(x, t), t)
    return emps.EmpsData(t=t, x=x, u=2.0 * a + F + 0.05 * rng.standard_normal(len(t)))


def test_a_held_parameter_is_not_searched_nor_counted():
    rec = _coulomb_viscous_record()
    free = identify_inverse(rec, model="static", terms=("viscous",), uncertainty=False)
    held = identify_inverse(rec, model="static", terms=("viscous",), uncertainty=False,
                            hold={"stribeck.shape": 1.0, "stribeck.excess_n": "floor"})
    assert held.parameters <= free.parameters - 2  # (V_S, with no hump to shape, may end at a bound too)
    curve = held.plant.friction.stribeck
    assert curve.shape == 1.0 and held.protocol_options["held"] == {"stribeck.shape": 1.0, "stribeck.excess_n": "floor"}
    # the floor of F_S - F_C is a thousandth of the force scale: no Stribeck hump left
    assert 0 < curve.static_n - curve.coulomb_n < 0.01 * curve.coulomb_n
    for hold, match in (({"c_n_per_s": 1.0}, "can be held are"), ({"stribeck.shape": -1.0}, "finite and > 0"),
                        ({"stribeck.shape": "top"}, "a number, floor or ceiling")):
        with pytest.raises(fl.InputError, match=match):
            identify_inverse(rec, model="static", hold=hold)


def test_a_flagged_model_competes_refitted_without_the_freedom_its_flags_name():
    from frictionlab.identify.compare import compare_on_record
    from frictionlab.identify.validate import flags, reduction

    rec = _coulomb_viscous_record()
    with pytest.warns(UserWarning, match="no idim-ls row"):  # a motion one way: sgn(v) is the offset
        table, fitted, _, sel = compare_on_record(rec, models=["static"], terms=("viscous",), folds=2)
    rows = {r.model: r for r in table.itertuples()}
    assert rows["static"].flags and rows["static"].reduced_to == "static-reduced"
    red = rows["static-reduced"]
    assert not red.flags and "stribeck.shape=1.0" in red.held and red.parameters < rows["static"].parameters
    # the reduced model fits as well (nothing was lost: the freedom had nothing to fit) and is the one chosen
    assert red.cv_mean <= rows["static"].cv_mean + 0.05
    assert sel["model"] == "static-reduced" and "static (reduced to static-reduced)" in sel["rule"]
    assert not flags(fitted["static-reduced"]) and reduction(fitted["static-reduced"], "static") is None


def test_an_element_not_pinned_down_removes_the_block():
    import dataclasses

    from frictionlab.identify.validate import reduction

    rec = _coulomb_viscous_record()
    f = identify_inverse(rec, model="maxwell-slip", blocks=2, terms=("viscous",), max_nfev=3)
    shaky = dataclasses.replace(f, model_std={**f.model_std, "stiffness_n_per_m[1]": 10 * f.model_values[
        "stiffness_n_per_m[1]"]})
    assert reduction(shaky, "maxwell-slip", 2) == {"elements": 1}
    # a single element's stiffness not pinned: presliding unresolved, the stiff limit is the static model
    one = dataclasses.replace(f, model_values={"stiffness_n_per_m[0]": 1e5}, model_std={"stiffness_n_per_m[0]": 1e6})
    assert reduction(one, "maxwell-slip", 1) == {"model": "static"}
    # a curve not pinned: its shape first, the Stribeck effect only in the next round
    curve = dataclasses.replace(f, model_values={"stribeck.coulomb_n": 1.0, "stribeck.shape": 2.0},
                                model_std={"stribeck.coulomb_n": 5.0, "stribeck.shape": 5.0})
    assert reduction(curve, "static") == {"hold": {"stribeck.shape": 1.0}}
    again = dataclasses.replace(curve, protocol_options={"held": {"stribeck.shape": 1.0}})
    assert reduction(again, "static") == {"hold": {"stribeck.shape": 1.0, "stribeck.excess_n": "floor",
                                                   "stribeck.stribeck_velocity_m_per_s": "ceiling"}}
    # LuGre's micro-damping alone not pinned: held at its floor (none)
    damp = dataclasses.replace(f, model_values={"sigma1_n_s_per_m": 3.0}, model_std={"sigma1_n_s_per_m": 30.0})
    assert reduction(damp, "lugre", 1) == {"hold": {"sigma1_n_s_per_m": "floor"}}


def test_a_rotary_comparisons_table_names_its_columns_and_parameters_in_rotary_units():
    import pandas as pd

    from frictionlab.identify.compare import table_in_units

    t = pd.DataFrame({"model": ["gms-2"], "mass_kg": [2e-3], "mass_std_kg": [1e-5], "mass_std_joint_kg": [2e-5],
                      "flags": ["stiffness_n_per_m[1] not pinned down (±80%); c_n_per_s not pinned down (±60%)"],
                      "held": ["stribeck.excess_n=floor, stribeck.shape=1.0"]})
    r = table_in_units(t, "rotary")
    assert list(r.columns) == ["model", "inertia_kg_m2", "inertia_std_kg_m2", "inertia_std_joint_kg_m2", "flags",
                               "held"]
    assert r["flags"][0] == ("stiffness_n_m_per_rad[1] not pinned down (±80%); c_n_m_per_s not pinned down (±60%)")
    assert r["held"][0] == "stribeck.excess_n_m=floor, stribeck.shape=1.0"
    assert table_in_units(t, "linear") is t
