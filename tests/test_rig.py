"""From a rig's records to a compensator: experiments, the virtual rig, identification from t,x,u."""
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.identify.rig import gaussian_pair, identify_from_rig
from frictionlab.io import plant_to_dict
from frictionlab.experiments.rig import EXPERIMENTS, experiment, run_rig

ROOT = Path(__file__).resolve().parents[1]
HIDDEN = fl.Plant(mass_kg=1.7, friction=fl.GMS(
    stiffness_n_per_m=[2e4, 8e3, 3e3], alpha=[0.5, 0.3, 0.2], c_n_per_s=60.0,
    stribeck=fl.ExponentialStribeck(coulomb_n=0.5, static_n=1.4, stribeck_velocity_m_per_s=2e-3, shape=1.3)))
ENCODER = fl.Sensing(encoder_resolution_m=1e-8, velocity="difference")
SMALL = dict(swarm=12, iterations=4, starts=1, maxfev=200)


@pytest.fixture(scope="module")
def rig_data():
    t_ref, x_ref = experiment("identification", sample_s=2e-4, duration_s=2.0)
    return run_rig(HIDDEN, t_ref, x_ref, sample_s=2e-4, sensing=ENCODER)


def test_the_filter_pair_is_exact_on_quadratics_and_commutes_with_differentiation():
    w, w2, half = gaussian_pair(1e-3, 2e-4)
    tau = np.arange(-half, half + 1) * 2e-4
    assert abs(w.sum() - 1) < 1e-15 and abs(w2.sum()) < 1e-6 and abs(np.dot(w2, tau ** 2 / 2) - 1) < 1e-12
    # w'' * sin = w * (sin)'' up to the kernel's sampling: the filtered equation holds as the raw one does
    t = np.arange(0, 1, 2e-4)
    x = np.sin(2 * np.pi * 5 * t)
    lhs = np.convolve(x, w2[::-1], "same")[half:-half]
    rhs = np.convolve(-(2 * np.pi * 5) ** 2 * x, w, "same")[half:-half]
    assert np.max(np.abs(lhs - rhs)) < 2e-5 * np.max(np.abs(rhs))  # measured 7e-6


def test_mass_and_friction_from_a_pid_loop_behind_a_10_nm_encoder(rig_data):
    """The issue's acceptance at a CI size (2 s of data, a short search): the mass within 3% (goal 1%) and
    the friction of a held-out motion within 3% NRMS (goal 1%). Measured with 4 s and the defaults
    (docs/identification.md): -0.18% and 0.017%."""
    t, x, u, _ = rig_data
    th = np.arange(0.0, 2.0, 2e-4)
    xh = 1.5e-3 * np.sin(1.6 * np.pi * th + 0.3) + 3e-5 * np.sin(10 * np.pi * th + 1.0)
    fh = fl.simulate_motion(HIDDEN.friction, th, xh).friction
    r = identify_from_rig(t, x, u, blocks=3, heldout=(th, xh, fh), **SMALL)
    assert abs(r.mass_kg / 1.7 - 1) < 0.01, r.mass_kg
    assert r.identification.heldout_normalised_rms_error < 0.01
    lo, hi = r.intervals["mass_kg"]
    assert lo < r.mass_kg < hi and (hi - lo) < 0.02 * r.mass_kg
    assert set(r.intervals) == set(r.pinned) and "k_1" in r.intervals and "sigma_S" in r.intervals
    # the identified model compensates the hidden plant far better than PID, within 2x of the oracle
    rms = [fl.track(HIDDEN, c, fl.Triangle(), t_end_s=2.0).rms_second_half()
           for c in (fl.ModelBased.from_plant(r.plant()), fl.Oracle(), fl.PID.paper_pid())]
    assert rms[0] < 2 * rms[1] < rms[2]


def test_a_motion_without_acceleration_cannot_give_a_mass():
    t = np.arange(0.0, 2.0, 2e-4)
    x = 2e-3 * t  # constant speed: inertia never shows
    u = 0.5 + 0.001 * np.sin(40 * t)
    with pytest.raises(fl.InputError, match="does not pin the mass down|no acceleration"):
        identify_from_rig(t, x, u, blocks=1, **SMALL)


@pytest.mark.parametrize("change, message", [
    (lambda t, x, u: (t[:100], x[:100], u[:100]), "at least 200"),
    (lambda t, x, u: (t, np.zeros_like(x), u), "column x is constant"),
    (lambda t, x, u: (t, x, np.full_like(u, 0.3)), "column u is constant"),
    (lambda t, x, u: (np.concatenate([t[:50], t[50:] + 1e-5]), x, u), "not uniformly sampled"),
    (lambda t, x, u: (t, np.where(np.arange(len(x)) == 7, np.nan, x), u), r"x\[7\] = nan"),
])
def test_bad_rig_data_is_named(rig_data, change, message):
    t, x, u, _ = rig_data
    with pytest.raises(fl.InputError, match=message):
        identify_from_rig(*change(t, x, u), blocks=3, **SMALL)


def test_experiments_start_at_rest_and_bad_kinds_are_named():
    for kind in EXPERIMENTS:
        t, x = experiment(kind, sample_s=1e-3)
        assert t[0] == 0 and x[0] == 0 and np.all(np.diff(t) > 0) and np.ptp(x) > 0, kind
        v = np.diff(x) / np.diff(t)
        assert abs(v[0]) < 1e-3, kind
    t, x = experiment("stribeck", sample_s=1e-3, n_speeds=3, speeds_m_per_s=(1e-4, 1e-2))
    v = np.diff(x) / 1e-3
    assert np.isclose(v.max(), 1e-2, rtol=1e-3) and np.isclose(v.min(), -1e-2, rtol=1e-3)
    with pytest.raises(fl.InputError, match="kind"):
        experiment("chirp")
    with pytest.raises(fl.InputError, match="speeds_m_per_s"):
        experiment("stribeck", speeds_m_per_s=(1e-2, 1e-4))


def test_the_cli_chain_experiment_rig_identify_track(tmp_path, capsys):
    params = tmp_path / "hidden.json"
    params.write_text(json.dumps(plant_to_dict(HIDDEN)))
    ref, data, truth, out = (tmp_path / n for n in ("ref.csv", "data.csv", "truth.csv", "p.json"))
    assert main(["experiment", "--kind", "identification", "--sample", "2e-4", "--duration", "2", "--out", str(ref)]) == 0
    assert "t,x,u" in capsys.readouterr().out
    assert main(["rig", "--params", str(params), "--experiment", str(ref), "--sample", "2e-4",
                 "--encoder-resolution", "1e-8", "--velocity", "difference", "--out", str(data),
                 "--truth", str(truth)]) == 0
    assert data.read_text().splitlines()[0] == "t,x,u"
    assert truth.read_text().splitlines()[0] == "t,x,friction"
    assert main(["identify", "--data", str(data), "--blocks", "3", "--inverse", "kernel", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    saved = json.loads(out.read_text())
    # what it prints is what it saved, and that is the hidden plant's mass within 1%
    printed = float(re.search(r"mass ([0-9.]+) kg", text).group(1))
    assert printed == pytest.approx(saved["mass_kg"], rel=1e-4) and "95%" in text and "not pinned down" in text
    assert saved["model"] == "gms" and abs(saved["mass_kg"] / HIDDEN.mass_kg - 1) < 0.01 and "intervals" in saved
    assert main(["track", "--params", str(params), "--controller", "model-based", "--friction-params", str(out),
                 "--reference", "triangle", "--t-end", "1", "--out", str(tmp_path / "o.csv")]) == 0
    # a file that is neither layout, and a rig without its plant
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x,force\n0,0,0\n")
    assert main(["identify", "--data", str(bad), "--blocks", "3", "--inverse", "kernel", "--out", str(out)]) == 2
    assert "neither t,x,friction" in capsys.readouterr().err


def test_the_chain_example_runs_at_its_small_size():
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "chain.py"), "--small"], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "| 10 nm encoder |" in p.stdout and "held-out motion" in p.stdout
