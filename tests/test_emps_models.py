"""The EMPS stage's record identified by every model (inverse dynamics by the benchmark's protocol),
its force predicted, its loop replayed, and the comparison against the benchmark's baselines."""
import gzip
import json
import math
import re
import shutil

import numpy as np
import pytest

import frictionlab as fl
from frictionlab import emps
from frictionlab.cli import main
from frictionlab.io import load_plant
from frictionlab.identify.inverse import drive_position, identify_inverse, predict_force
from frictionlab.experiments.replay import replay, rig_controller

PUB = emps.PUBLISHED


@pytest.fixture(scope="module")
def data():
    return emps.load()


@pytest.fixture(scope="module")
def csv_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("emps") / "emps.csv"
    with gzip.open(emps.DATA_FILE) as f, open(path, "wb") as g:
        shutil.copyfileobj(f, g)
    return path


@pytest.fixture(scope="module")
def static_asymmetric(data):
    return identify_inverse(data, model="static", terms="viscous,asymmetry")


def test_a_static_model_with_asymmetry_beats_the_asymmetric_baseline_and_pins_the_mass(static_asymmetric):
    f = static_asymmetric
    # measured: 2.945 % (the asymmetric IDIM-LS: 3.1117 %), the mass 95.156 kg (IDIM-LS 95.11)
    assert f.relerr_percent < PUB["relerr"] and f.relerr_percent < emps.PUBLISHED_ASYMMETRIC["relerr"]
    assert abs(f.mass_kg / PUB["M"] - 1) < 0.005
    lo, hi = f.intervals["mass_kg"]
    assert lo < f.mass_kg < hi and (hi - lo) / f.mass_kg < 0.01
    # the asymmetry carries one constant: offset and Coulomb asymmetry are one column, never two
    assert list(f.linear) == ["mass_kg", "viscous_n_s_per_m", "viscous_asymmetry_n_s_per_m", "offset_n"]
    both = identify_inverse(emps.load(), model="static", terms="viscous,asymmetry,offset", max_nfev=2)
    assert list(both.linear) == list(f.linear)
    # the screw is stiffer backward: F_v- > F_v+ (published 240.4 against 166.7 N s/m)
    assert f.linear["viscous_asymmetry_n_s_per_m"] < 0


def test_the_prediction_of_the_identified_model_is_the_fit(data, static_asymmetric, tmp_path):
    """predict_force runs the model the parameter file holds; on the data it was fitted to it gives the
    fit's own relative error: the fit's linear columns are the model's own velocity and position."""
    f = static_asymmetric
    p = predict_force(f.plant, data)
    # measured: 8e-7 N at most on forces of ~100 N (the core's terms integrate their own position)
    assert np.max(np.abs(emps.protocol(data).decimated(p.u_pred) - f.decimated_prediction)) < 1e-5
    assert p.relerr_percent == pytest.approx(f.relerr_percent, rel=1e-6)
    # the file round trip: what predict and simulate --params load is the same plant
    path = f.save(tmp_path / "p.json")
    saved = json.loads(path.read_text())
    assert saved["fit"]["terms"] == ["viscous", "asymmetry"] and saved["fit"]["method"] == "inverse-dynamics"
    again = predict_force(load_plant(path), data)
    assert np.array_equal(again.u_pred, p.u_pred)


def test_a_model_is_driven_half_a_sample_ahead_so_its_velocity_is_the_protocols(data):
    p = emps.protocol(data)
    x = drive_position(p)
    v = np.diff(x) / np.diff(p.t)
    # the segment ending at t_k has the central difference's velocity (the clock's jitter aside)
    assert np.allclose(v[:-1], p.v[1:-1], rtol=1e-4, atol=1e-9)


def test_a_dynamic_model_and_a_held_out_block(data):
    f = identify_inverse(data, model="lugre", terms="viscous,asymmetry", train_fraction=0.8)
    assert f.relerr_heldout_percent is not None and f.train_rows.mean() == pytest.approx(0.8, abs=0.01)
    # measured: 2.97 % fitted, 3.00 % held out; the asymmetric baseline refitted on the block: 3.20 %
    assert f.relerr_heldout_percent < 3.2
    assert isinstance(f.plant.friction, fl.WithTerms) and f.plant.friction.kind == "lugre"
    # the curve is pinned down (measured: F_S 18.1 +- 0.2 N), the bristle's stiffness is not (3e6 +- 1e7)
    v, sd = f.model_values, f.model_std
    assert sd["stribeck.static_n"] < 0.05 * v["stribeck.static_n"]
    assert sd["sigma0_n_per_m"] > 0.5 * v["sigma0_n_per_m"]
    assert set(v) <= set(f.intervals)


def test_gms_slip_constant_is_bounded_by_physics(data):
    """s(v)/C between a sample period and a tenth of the record (an unbounded fit drove C to 0.014 N/s)."""
    f = identify_inverse(data, model="gms", blocks=2, terms="viscous,asymmetry", max_nfev=6)
    g = f.plant.friction.model
    record = data.t[-1] - data.t[0]
    assert g.c_n_per_s >= g.stribeck.static_n / (0.1 * record) * (1 - 1e-9)
    assert g.c_n_per_s <= g.stribeck.coulomb_n / 1e-3 * (1 + 1e-6) or g.stribeck.coulomb_n < 1.0


def _independent_replay(data, m, fv, fc, offset):
    """The benchmark's loop on m a = u - F_v v - F_c sgn v - offset (sgn 0 = 0), RK4 at 0.1 ms, written
    here from the benchmark's definitions alone (no frictionlab code)."""
    g, kp, kv = 35.15065188, 160.18, 243.45
    T = (data.t[-1] - data.t[0]) / (len(data.t) - 1)
    b, a = __import__("scipy.signal", fromlist=["butter"]).butter(4, 100.0 / (0.5 / T))
    xf = emps.matlab_filtfilt(b, a, data.x)
    vf = emps.diffcent(xf, T)
    x, v = xf[0], vf[0]
    xm1 = xm2 = x
    h = T / 10

    def acc(v, u):
        return (u - fv * v - fc * (1.0 if v > 0 else -1.0 if v < 0 else 0.0) - offset) / m

    xs, us = [], []
    for k in range(len(data.t)):
        xs.append(x)
        vm = (x - xm2) / (2 * T)                     # ((x_k + x_k-1)/2 - (x_k-1 + x_k-2)/2) / T
        nu = min(max(kp * kv * (data.x_ref[k] - x) - kv * vm, -10.0), 10.0)
        u = g * nu
        us.append(u)
        xm2, xm1 = xm1, x
        for _ in range(10):
            k1x, k1v = v, acc(v, u)
            k2x, k2v = v + 0.5 * h * k1v, acc(v + 0.5 * h * k1v, u)
            k3x, k3v = v + 0.5 * h * k2v, acc(v + 0.5 * h * k2v, u)
            k4x, k4v = v + h * k3v, acc(v + h * k3v, u)
            x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
            v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    xs = np.array(xs)
    vs = emps.diffcent(xs, T)
    k = slice(49, None)
    return {"position": emps.relerr(xf[k], xs[k]), "velocity": emps.relerr(vf[k], vs[k]),
            "acceleration": emps.relerr(emps.diffcent(vf, T)[k], emps.diffcent(vs, T)[k]),
            "force": emps.relerr(data.u[k], np.array(us)[k])}


def test_the_replay_of_the_baseline_agrees_with_an_independent_simulation_of_the_loop(data):
    from frictionlab.paper.emps2019 import baseline_plant

    base = emps.idim_ls(data)
    r = replay(baseline_plant(base), data)
    p = base.parameters
    ref = _independent_replay(data, p["M"], p["F_v"], p["F_c"], p["offset"])
    # measured: ours 0.001085 / 0.1248 / 4.770 / 4.571 %, the independent loop 0.001085 / 0.1247 / 4.772 /
    # 4.569 %: 0.1 % apart at most (the bar is 10 %; asserted with a margin of 10x the measurement)
    for k in ("position", "velocity", "acceleration", "force"):
        assert r.errors[k] == pytest.approx(ref[k], rel=0.01), (k, r.errors[k], ref[k])
    # far from the published Simulink run's 0.0138 / 0.229 / 8.60 / 5.848 % in position: that run
    # differs from the loop the benchmark describes (its solver and its start are not published)
    assert r.errors["position"] < 0.0138


def test_the_loop_parts_are_the_benchmarks(data):
    pid, sensing, actuation = rig_controller()
    assert pid.kp == pytest.approx(35.15065188 * 160.18 * 243.45) and pid.derivative == "measurement"
    assert sensing.velocity == "averaged" and actuation.u_max_n == pytest.approx(351.5065188)
    # the derivative on the measurement, the averaged velocity: from the record of a short run
    plant = fl.Plant(95.0, fl.StaticFriction(stribeck=fl.ExponentialStribeck(20.0, 20.0, 1.0, 1.0)))
    r = fl.track(plant, pid, fl.Triangle(), t_end_s=0.05, sample_s=1e-3, sensing=sensing, actuation=actuation)
    xm = r.x_measured
    vm = np.concatenate([[0.0], (xm[1:2] - xm[0]) / 2e-3, (xm[2:] - xm[:-2]) / 2e-3])
    assert np.allclose(r.v_measured, vm, rtol=1e-12, atol=1e-15)
    assert np.allclose(r.terms["d"], -pid.kd * vm, rtol=1e-12, atol=1e-12)


def test_identify_predict_and_replay_from_the_command_line(csv_file, static_asymmetric, tmp_path, capsys):
    # the record as the benchmark ships it: jittered clock, an x_ref column; the command identifies what
    # the API identifies on the record it loads, and predict scores the file's model as identify did
    out, pred, sim = tmp_path / "p.json", tmp_path / "pred.csv", tmp_path / "sim.csv"
    assert main(["identify", "--data", str(csv_file), "--model", "static", "--terms", "viscous,asymmetry",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    relerr = float(re.search(r"relerr ([0-9.]+)", text).group(1))
    mass = float(re.search(r"mass ([0-9.]+)", text).group(1))
    f = static_asymmetric
    assert relerr == pytest.approx(f.relerr_percent, abs=0.006) and mass == pytest.approx(f.mass_kg, rel=1e-3)
    assert relerr < PUB["relerr"] and abs(mass / PUB["M"] - 1) < 0.005
    assert main(["predict", "--params", str(out), "--data", str(csv_file), "--out", str(pred)]) == 0
    assert float(re.search(r"relerr ([0-9.]+)", capsys.readouterr().out).group(1)) == pytest.approx(relerr, abs=0.006)
    rows = pred.read_text().splitlines()
    # one row per input row, the protocol's first 49 (dropped) empty, and the 95% band around u_pred
    assert rows[0] == "t,u_pred,friction_n,u_lo,u_hi" and len(rows) == 1 + len(emps.load(csv_file).t)
    assert rows[1].split(",")[1:] == ["", "", "", ""] and rows[49].split(",")[1] == "" and rows[50].split(",")[1]
    lo, mid, hi = (float(v) for v in (rows[1000].split(",")[3], rows[1000].split(",")[1], rows[1000].split(",")[4]))
    assert lo < mid < hi
    assert main(["rig", "--replay", str(csv_file), "--params", str(out), "--out", str(sim)]) == 0
    line = capsys.readouterr().out
    assert "position" in line and "force" in line
    assert sim.read_text().splitlines()[0] == "t,x_sim,v_sim,a_sim,u_sim"
    # the parameter file drives every other command
    force = tmp_path / "f.csv"
    force.write_text("t,u\n0,30\n0.01,30\n")
    assert main(["simulate", "--params", str(out), "--force", str(force), "--out", str(tmp_path / "s.csv")]) == 0
    # volts: the same record with u / g_tau and the gain given identifies the same mass
    volts = tmp_path / "volts.csv"
    d = emps.load(csv_file)
    np.savetxt(volts, np.column_stack([d.t, d.x, d.u / 35.15065188]), delimiter=",", header="t,x,u", comments="")
    assert main(["identify", "--data", str(volts), "--model", "static", "--force-gain", "35.15065188",
                 "--terms", "viscous,asymmetry", "--out", str(tmp_path / "v.json")]) == 0
    assert json.loads((tmp_path / "v.json").read_text())["plant"]["mass_kg"] == pytest.approx(
        json.loads(out.read_text())["plant"]["mass_kg"], rel=1e-9)


@pytest.mark.parametrize("case, match", [
    ("decreasing", "must increase"), ("nan", "nan"),
    ("still", "never changes"), ("short", "too few"), ("gain", "force-gain"), ("terms", "invalid terms"),
])
def test_bad_records_are_one_named_error_with_exit_status_2(csv_file, tmp_path, capsys, case, match):
    d = emps.load(csv_file)
    t, x, u = d.t[:3000].copy(), d.x[:3000].copy(), d.u[:3000].copy()
    extra = []
    if case == "decreasing":
        t[10] = t[8]
    elif case == "nan":
        x[5] = math.nan
    elif case == "still":
        x[:] = 0.1
    elif case == "short":
        t, x, u = t[:150], x[:150], u[:150]
    elif case == "gain":
        extra = ["--force-gain", "-1"]
    elif case == "terms":
        extra = ["--terms", "viscous,ripple"]
    path = tmp_path / "bad.csv"
    np.savetxt(path, np.column_stack([t, x, u]), delimiter=",", header="t,x,u", comments="")
    status = main(["identify", "--data", str(path), "--model", "static", "--out", str(tmp_path / "o.json")] + extra)
    err = capsys.readouterr().err
    # one line, naming what is wrong
    assert status == 2 and match in err and err.count("\n") == 1, err


def test_compare_models_on_the_record_and_the_reproduction(csv_file, tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare-models", "--data", str(csv_file), "--models", "static,dahl", "--terms", "viscous,asymmetry",
                 "--folds", "2", "--out", str(out)]) == 0
    table = (out / "models.csv").read_text().splitlines()
    names = [r.split(",")[0] for r in table[1:]]
    assert set(names) == {"static", "dahl", "idim-ls", "idim-ls-asymmetric"}
    md = (out / "models.md").read_text()
    assert "static model with the same terms" in md and "Recommended: **" in md
    fit = json.loads((out / "params" / "dahl.json").read_text())["fit"]
    assert len(fit["cross_validation"]["relerr_percent"]) == 2
    assert (out / "params" / "dahl.json").exists() and (out / "heldout.png").stat().st_size > 10_000

    rep = tmp_path / "rep"
    assert main(["reproduce", "--paper", "emps-2019", "--quick", "--out", str(rep)]) == 0
    s = json.loads((rep / "summary.json").read_text())
    for k, pub in (("M", 95.1089), ("F_v", 203.5034), ("F_c", 20.3935), ("offset", -3.1648)):
        assert s["baseline"][k] == pytest.approx(pub, abs=1e-4)
    assert s["baseline"]["relerr"] == pytest.approx(4.0834, abs=1e-4)
    # the two models, and the reduction of whichever the quick search leaves flagged (its curve not pinned)
    assert {"static", "dahl"} <= set(s["models"]) and s["best_model"] in s["models"]
    assert all(m in ("static", "dahl") or m in ("static-reduced", "dahl-reduced") for m in s["models"])
    for m in s["models"].values():
        assert {"relerr_direct", "relerr_heldout", "cv_mean", "cv_folds", "mass_kg", "parameters", "seconds"} <= set(m)
    assert s["best_model"] == s["selection"]["model"]
    best = rep / "params" / f"{s['best_model']}.json"
    assert main(["track", "--params", str(best), "--controller", "pd", "--reference", "triangle", "--t-end", "0.05",
                 "--out", str(tmp_path / "t.csv")]) == 0
    for png in ("force_time.png", "force_velocity_position.png", "replay.png"):
        assert (rep / png).stat().st_size > 10_000


def test_a_record_on_an_uneven_clock_is_resampled_and_says_so(csv_file, tmp_path, capsys):
    # 1% of a step off from sample 10 on: beyond a clock's jitter; the record is identified on its mean
    # step, linearly interpolated, and the fit record states the interpolation's error
    d = emps.load(csv_file)
    t, x, u = d.t[:6000].copy(), d.x[:6000].copy(), d.u[:6000].copy()
    t[10:] += 1e-5
    path = tmp_path / "uneven.csv"
    np.savetxt(path, np.column_stack([t, x, u]), delimiter=",", header="t,x,u", comments="")
    assert main(["identify", "--data", str(path), "--model", "static", "--out", str(tmp_path / "o.json")]) == 0
    fit = json.loads((tmp_path / "o.json").read_text())["fit"]
    (r,) = fit["protocol"]["resampled"]
    assert r["samples"] == 6000 and r["step_s"] == pytest.approx((t[-1] - t[0]) / 5999)
    assert 0 < r["x_error"] < 1e-6 and r["u_error"] > 0
    with pytest.raises(fl.InputError, match="not uniformly sampled"):
        emps.idim_ls(emps.EmpsData(t=t, x=x, u=u))   # the benchmark's own protocol keeps its check
