import json
import subprocess
import sys

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.simulate.reference import solve_ivp_zoh


def write(path, text):
    path.write_text(text)
    return path


def run_cli(*args):
    """The installed console script, as a user runs it."""
    return subprocess.run([sys.executable, "-m", "frictionlab.cli", *map(str, args)], capture_output=True, text=True)


def test_simulate_contract(tmp_path, reversal_profile):
    t, u = reversal_profile
    force = write(tmp_path / "force.csv", "t,u\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, u)))
    out = tmp_path / "out.csv"
    p = run_cli("simulate", "--force", force, "--out", out)
    assert p.returncode == 0, p.stderr
    lines = out.read_text().splitlines()
    assert lines[0] == "t,x,v,u,friction,F_1,F_2,F_3,F_4,stick_1,stick_2,stick_3,stick_4"
    assert len(lines) == 1 + len(t)
    data = np.genfromtxt(out, delimiter=",", names=True)
    np.testing.assert_array_equal(data["t"], t)
    np.testing.assert_array_equal(data["u"], u)
    x_ref, _ = solve_ivp_zoh(fl.Plant.paper(), t, u)
    assert np.abs(data["x"] - x_ref).max() <= 1e-9
    assert set(np.unique(data["stick_1"])) <= {0.0, 1.0}
    np.testing.assert_allclose(data["F_1"] + data["F_2"] + data["F_3"] + data["F_4"], data["friction"], atol=1e-15)


def test_params_toml_and_json_layouts(tmp_path):
    force = write(tmp_path / "f.csv", "t,u\n0,0.8\n0.05,0\n")
    toml = write(tmp_path / "p.toml", """
[plant]
mass_kg = 2.0
[friction]
stiffness_n_per_m = [2e4, 1e4]
alpha = [0.6, 0.4]
c_n_per_s = 30.0
[friction.stribeck]
kind = "exponential"
coulomb_n = 0.3
static_n = 0.9
stribeck_velocity_m_per_s = 2e-3
shape = 1.0
""")
    js = write(tmp_path / "p.json", json.dumps({"k": [2e4, 1e4], "alpha": [0.6, 0.4], "C": 30.0, "mass_kg": 2.0,
                                                "stribeck": {"F_C": 0.3, "F_S": 0.9, "V_S": 2e-3, "sigma_S": 1.0},
                                                "rms_error": 0.01}))
    outs = []
    for params in (toml, js):
        out = tmp_path / (params.stem + params.suffix + ".csv")
        assert main(["simulate", "--force", str(force), "--out", str(out), "--params", str(params)]) == 0
        outs.append(np.genfromtxt(out, delimiter=",", names=True))
    assert outs[0].dtype.names[-1] == "stick_2"
    np.testing.assert_array_equal(outs[0]["x"], outs[1]["x"])


@pytest.mark.parametrize("text, needle", [
    ("t,v\n0,1\n0.1,0\n", "missing column 'u'"),
    ("t\n0\n0.1\n", "missing column 'u'"),
    ("t,u\n0,1\n0.1,abc\n", "row 2, column 'u': 'abc' is not a number"),
    ("t,u\n0,1\n0.1,nan\n", "row 2, column 'u': 'nan' is not a finite number"),
    ("t,u\n0,1\n0.1,1\n0.1,0\n", "row 3, column 't'"),
    ("t,u\n0,1\n0.2,1\n0.1,0\n", "row 3, column 't'"),
    ("t,u\n0.1,1\n0.2,0\n", "must start at t = 0"),
    ("t,u\n0,1\n", "at least 2"),
    ("", "empty"),
    ("t,u,w\n0,1,2\n0.1,0,2\n", "unexpected column 'w'"),
    ("t,u\n0,1\n0.1\n", "row 2 has 1 cells"),
])
def test_bad_force_files_give_one_clear_line(tmp_path, text, needle):
    force = write(tmp_path / "f.csv", text)
    p = run_cli("simulate", "--force", force, "--out", tmp_path / "o.csv")
    assert p.returncode == 2
    assert needle in p.stderr
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize("params, needle", [
    ('[friction]\nalpha = [0.5, 0.6, 0.0, 0.1]\n', "alpha[2] = 0"),
    ('[friction]\nalpha = [0.5, 0.6, 0.1, 0.1]\n', "sum(alpha) = 1.3"),
    ('[plant]\nmass_kg = -1\n', "mass_kg = -1"),
    ('[friction]\nc_n_per_s = 0\n', "c_n_per_s = 0"),
    ('[friction.stribeck]\nkind = "exponential"\nstatic_n = 0.1\n', "static_n = 0.1"),
    ('[friction.stribeck]\nkind = "exponential"\nshape = nan\n', "shape = NaN"),
    ('[friction]\nstiffnes_n_per_m = [1]\n', "unknown key 'stiffnes_n_per_m'"),
    ('[friction\n', "not valid TOML"),
])
def test_bad_params_give_one_clear_line(tmp_path, params, needle):
    force = write(tmp_path / "f.csv", "t,u\n0,1\n0.1,0\n")
    pfile = write(tmp_path / "p.toml", params)
    p = run_cli("simulate", "--force", force, "--out", tmp_path / "o.csv", "--params", pfile)
    assert p.returncode == 2, p.stderr
    assert needle in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr


@pytest.mark.parametrize("dt", ["0", "-1e-4", "nan", "inf", "fast"])
def test_bad_dt(tmp_path, dt):
    force = write(tmp_path / "f.csv", "t,u\n0,1\n0.1,0\n")
    p = run_cli("simulate", "--force", force, "--out", tmp_path / "o.csv", "--dt", dt)
    assert p.returncode == 2 and "dt" in p.stderr and "Traceback" not in p.stderr


def test_blow_up_exits_non_zero_with_the_time(tmp_path):
    force = write(tmp_path / "f.csv", "t,u\n0,3\n1,0\n")
    pfile = write(tmp_path / "p.toml", '[friction]\nstiffness_n_per_m = [1e4]\nalpha = [1.0]\n'
                                       '[friction.stribeck]\nkind = "polynomial"\ncoefficients = [1.0, -1000.0]\n')
    p = run_cli("simulate", "--force", force, "--out", tmp_path / "o.csv", "--params", pfile)
    assert p.returncode == 1 and "t = " in p.stderr and "Traceback" not in p.stderr


def test_missing_file_is_one_line(tmp_path):
    p = run_cli("simulate", "--force", tmp_path / "nope.csv", "--out", tmp_path / "o.csv")
    assert p.returncode == 2 and "nope.csv" in p.stderr and "Traceback" not in p.stderr


def test_console_script_is_installed():
    import shutil
    exe = shutil.which("frictionlab")
    assert exe, "the frictionlab console script must be on PATH"
    p = subprocess.run([exe, "--help"], capture_output=True, text=True)
    assert p.returncode == 0 and "simulate" in p.stdout


def test_demo_writes_figures(tmp_path):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    for name in ("demo_force.png", "demo_force.csv", "demo_hysteresis.png", "demo_hysteresis.csv"):
        assert (tmp_path / name).stat().st_size > 1000
