"""The controllers behind the C ABI (crates/frictionlab-ffi), called from C programs built here with cc."""
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import frictionlab as fl
from frictionlab import _core
from frictionlab.drive import flat_values

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples" / "c"
INCLUDE = ROOT / "crates" / "frictionlab-ffi" / "include"

pytestmark = pytest.mark.skipif(shutil.which("cc") is None or shutil.which("cargo") is None,
                                reason="needs a C compiler and cargo")


@pytest.fixture(scope="module")
def library():
    """The static library, built in release as a drive's build would."""
    subprocess.run(["cargo", "build", "-p", "frictionlab-ffi", "--release", "--locked", "--quiet"], cwd=ROOT,
                   check=True, timeout=1800)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    lib = target / "release" / "libfrictionlab_ffi.a"
    assert lib.exists()
    return lib


def build(library, name, tmp_path) -> Path:
    exe = tmp_path / name
    subprocess.run(["cc", "-O2", "-Wall", "-Wextra", "-Werror", "-I", str(INCLUDE), str(EXAMPLES / f"{name}.c"),
                    str(library), "-lm", "-lpthread", "-ldl", "-o", str(exe)], check=True, timeout=300)
    return exe


def test_the_c_example_tracks_the_triangle_over_100_times_better_than_the_c_pid(library, tmp_path):
    out = subprocess.run([str(build(library, "closed_loop", tmp_path))], capture_output=True, text=True,
                         check=True, timeout=300).stdout
    ratio = float(re.search(r"PID/adaptive ([0-9.]+)", out).group(1))
    e_adaptive = float(re.search(r"adaptive ([0-9.e+-]+) m", out).group(1))
    e_pid = float(re.search(r"PID ([0-9.e+-]+) m", out).group(1))
    # against frictionlab's own loop on the same scenario (the paper's plant, the triangle, a differenced
    # velocity, the last 2 s of 60 s): the C plant is a semi-implicit Euler of the same GMS, which PID's
    # error, friction's, does not feel (measured: 5.2e-6 m both) and the adaptive floor, presliding's,
    # does (4.0e-8 m against the exact plant's 3.05e-8 m)
    sensing = fl.Sensing(velocity="difference")
    rms = lambda c: fl.track(fl.Plant.paper(), c, fl.Triangle(), t_end_s=60.0, sensing=sensing).rms(58.0, 60.0)  # noqa: E731
    assert e_pid == pytest.approx(rms(fl.PID.paper_pid()), rel=0.05), out
    assert 1.0 <= e_adaptive / rms(fl.AdaptiveGMS.paper()) <= 1.5, out
    # and, as a regression value, the ratio: measured 129.5 on x86-64 with glibc; the run is
    # deterministic, and another maths library moves its last bits, not the ratio: +-8%
    assert 120.0 <= ratio <= 140.0, out
    single = float(re.search(r"f32/f64 ([0-9.]+)", out).group(1))
    assert 0.95 <= single <= 1.05, out  # measured: 0.999 (the f32 law as accurate as the f64 one)
    # learning after the plant step (the deferred pair) is the same run: the example exits 1 if not
    assert "the same error and estimates, bit for bit" in out, out


def test_every_misuse_from_c_gets_a_status(library, tmp_path):
    p = subprocess.run([str(build(library, "bad_input", tmp_path))], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr


@pytest.mark.parametrize("sensing", [None, fl.Sensing(encoder_resolution_m=1e-8, velocity="difference")],
                         ids=["ideal", "10 nm encoder"])
def test_the_c_called_compensator_is_the_simulated_one_to_the_last_bit(library, tmp_path, sensing):
    """fl.track's recorded measurement stream, replayed through the C ABI, gives the very forces the
    simulation's compensator commanded."""
    r = fl.track(fl.Plant.paper(), fl.AdaptiveGMS.paper(), fl.Triangle(), t_end_s=2.0, sensing=sensing)
    stream = np.column_stack([r.time, r.x_measured, r.v_measured, r.x_ref, r.v_ref, r.a_ref])
    csv = tmp_path / "stream.csv"
    np.savetxt(csv, stream, delimiter=",", header="t,x,v,x_ref,v_ref,a_ref", comments="", fmt="%.17g")
    with csv.open() as fh:
        out = subprocess.run([str(build(library, "replay", tmp_path)), "1e-4"], stdin=fh, capture_output=True,
                             text=True, check=True, timeout=300).stdout.split()
    u_c = np.array([float.fromhex(v) for v in out])
    assert len(u_c) == len(r.u_command)
    assert np.array_equal(u_c.view(np.uint64), r.u_command.view(np.uint64)), \
        f"first difference at sample {np.flatnonzero(u_c != r.u_command)[:1]}"




_C_MODELS = {
    "gms": fl.GMS.paper(),
    "lugre": fl.LuGre.benchmark(),
    "dahl": fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=1.0, viscous_n_s_per_m=0.4),
    "elasto-plastic": fl.ElastoPlastic(sigma0_n_per_m=1e5, sigma1_n_s_per_m=300.0, viscous_n_s_per_m=0.4,
                                       breakaway_deflection_m=1e-6, stribeck=fl.ExponentialStribeck.paper()),
    "maxwell-slip": fl.MaxwellSlip(stiffness_n_per_m=[1e4, 5e3], thresholds_n=[0.4, 0.6], viscous_n_s_per_m=0.1),
    "static": fl.StaticFriction(stribeck=fl.ExponentialStribeck.paper(), viscous_n_s_per_m=0.2),
}


def test_the_c_abi_offers_every_model_of_the_registry():
    assert sorted(_C_MODELS) == sorted(_core.MODEL_KINDS), "a model of the registry is missing from this test"


@pytest.mark.parametrize("kind", sorted(_C_MODELS))
def test_the_c_model_based_compensator_over_every_model_is_the_simulated_one(library, tmp_path, kind):
    """The model-based compensator through the C ABI, built from the model's values in the core's
    parameter order (the same constructor the binding uses), replays fl.track's measurement stream
    with the very forces the simulation's compensator commanded, over every model of the registry."""
    model = _C_MODELS[kind]
    plant = fl.Plant(1.0, model)
    ctrl = fl.ModelBased(model, mass_kg=1.0, kappa=200.0, ki_n_per_m_s=0.0, follow="both")
    r = fl.track(plant, ctrl, fl.Triangle(), t_end_s=0.5,
                 sensing=fl.Sensing(encoder_resolution_m=1e-8, velocity="difference"))
    values = flat_values(model)  # the exporter's, what the c-header writes
    elements = len(getattr(model, "stiffness_n_per_m", [0.0]))
    head = [str(list(_core.MODEL_KINDS).index(kind)), str(elements), "1.0", "200.0", "0.0", "2", str(len(values))]
    stream = np.column_stack([r.time, r.x_measured, r.v_measured, r.x_ref, r.v_ref, r.a_ref])
    csv = tmp_path / "stream.csv"
    with csv.open("w") as fh:
        fh.write(",".join(head + [repr(v) for v in values]) + "\n")
        np.savetxt(fh, stream, delimiter=",", header="t,x,v,x_ref,v_ref,a_ref", comments="", fmt="%.17g")
    with csv.open() as fh:
        p = subprocess.run([str(build(library, "replay_model", tmp_path)), "1e-4"], stdin=fh, capture_output=True,
                           text=True, check=True, timeout=300)
    names, c_kind = p.stderr.splitlines()[:2]
    assert c_kind == kind
    assert names.split(",") == [q.name for q in model.parameters()]
    u_c = np.array([float.fromhex(v) for v in p.stdout.split()])
    assert len(u_c) == len(r.u_command)
    assert np.array_equal(u_c.view(np.uint64), r.u_command.view(np.uint64)), \
        f"{kind}: first difference at sample {np.flatnonzero(u_c != r.u_command)[:1]}"
    assert np.abs(r.u_command).max() > 0.1


_HEADER_TERMS = {
    "none": None,
    "series": fl.Terms(offset_n=0.05, viscous_asymmetry_n_s_per_m=0.3, map_period_m=2e-3,
                       map_cos_n=(0.1, 0.0, 0.02), map_sin_n=(0.0, -0.05, 0.01)),
    "table": fl.Terms(map_period_m=1e-3, map_table_n=tuple(0.1 * np.sin(np.arange(64) * 0.7) ** 3),
                      drift_amplitude=-0.1, drift_time_constant_s=0.2),
}


@pytest.mark.parametrize("kind, terms", [("gms", "none"), ("lugre", "none"), ("static", "none"), ("gms", "table"),
                                         ("static", "series"), ("lugre", "table")])
def test_a_c_header_export_initialises_the_c_compensator_that_the_simulation_runs(library, tmp_path, kind, terms):
    """`frictionlab export --format c-header`'s header, compiled into a C program, initialises the
    model-based compensator that replays fl.track's measurement stream with the very forces the
    simulation's compensator commanded: the header is read back by the compiler and the C ABI; a model
    with terms through fl_model_based_init_model_terms, its map (a series or a table) read from the
    header's static array."""
    from frictionlab.cli import main

    model = _C_MODELS[kind] if _HEADER_TERMS[terms] is None else fl.WithTerms(_C_MODELS[kind], _HEADER_TERMS[terms])
    plant = fl.Plant(1.0, model)
    params = tmp_path / "p.json"
    params.write_text(json.dumps(fl.io.plant_to_dict(plant)))
    header = tmp_path / "model.h"
    assert main(["export", "--params", str(params), "--format", "c-header", "--name", "FL_STAGE", "--kappa",
                 "150", "--follow", "both", "--out", str(header)]) == 0
    exe = tmp_path / "replay_model_header"
    subprocess.run(["cc", "-O2", "-Wall", "-Wextra", "-Werror", "-I", str(INCLUDE), "-I", str(tmp_path),
                    "-DMODEL_HEADER=\"model.h\"", str(EXAMPLES / "replay_model.c"), str(library), "-lm", "-lpthread",
                    "-ldl", "-o", str(exe)], check=True, timeout=300)
    ctrl = fl.ModelBased(model, mass_kg=1.0, kappa=150.0, ki_n_per_m_s=0.0, follow="both")
    r = fl.track(plant, ctrl, fl.Triangle(), t_end_s=0.3,
                 sensing=fl.Sensing(encoder_resolution_m=1e-8, velocity="difference"))
    csv = tmp_path / "stream.csv"
    np.savetxt(csv, np.column_stack([r.time, r.x_measured, r.v_measured, r.x_ref, r.v_ref, r.a_ref]), delimiter=",",
               header="t,x,v,x_ref,v_ref,a_ref", comments="", fmt="%.17g")
    with csv.open() as fh:
        p = subprocess.run([str(exe), "1e-4"], stdin=fh, capture_output=True, text=True, check=True, timeout=300)
    assert p.stderr.split()[0] == kind
    u_c = np.array([float.fromhex(v) for v in p.stdout.split()])
    assert np.array_equal(u_c.view(np.uint64), r.u_command.view(np.uint64))


@pytest.mark.parametrize("kind", ["gms", "static"])
def test_the_c_abi_splits_the_command_as_the_simulation_does(library, tmp_path, kind):
    """fl_last_split after each step: the feedback, the reference's inertia and the compensation of the
    command, the very values fl.track's u_feedback, u_feedforward and u_compensation hold."""
    model = _C_MODELS[kind]
    plant = fl.Plant(1.0, model)
    ctrl = fl.ModelBased(model, mass_kg=1.0, kappa=200.0, ki_n_per_m_s=0.0, follow="both")
    r = fl.track(plant, ctrl, fl.Triangle(), t_end_s=0.3,
                 sensing=fl.Sensing(encoder_resolution_m=1e-8, velocity="difference"))
    values = flat_values(model)
    elements = len(getattr(model, "stiffness_n_per_m", [0.0]))
    head = [str(list(_core.MODEL_KINDS).index(kind)), str(elements), "1.0", "200.0", "0.0", "2", str(len(values))]
    csv = tmp_path / "stream.csv"
    with csv.open("w") as fh:
        fh.write(",".join(head + [repr(v) for v in values]) + "\n")
        np.savetxt(fh, np.column_stack([r.time, r.x_measured, r.v_measured, r.x_ref, r.v_ref, r.a_ref]),
                   delimiter=",", header="t,x,v,x_ref,v_ref,a_ref", comments="", fmt="%.17g")
    with csv.open() as fh:
        p = subprocess.run([str(build(library, "replay_model", tmp_path)), "1e-4", "split"], stdin=fh,
                           capture_output=True, text=True, check=True, timeout=300)
    rows = np.array([[float.fromhex(v) for v in line.split()] for line in p.stdout.splitlines()])
    for j, col in enumerate((r.u_command, r.u_feedback, r.u_feedforward, r.u_compensation)):
        assert np.array_equal(rows[:, j].view(np.uint64), col.view(np.uint64)), j
    assert np.abs(rows[:, 3]).max() > 0.1


def _replay_baseline(library, tmp_path, r, args):
    stream = np.column_stack([r.time, r.x_measured, r.v_measured, r.x_ref, r.v_ref, r.a_ref])
    csv = tmp_path / "stream.csv"
    np.savetxt(csv, stream, delimiter=",", header="t,x,v,x_ref,v_ref,a_ref", comments="", fmt="%.17g")
    with csv.open() as fh:
        p = subprocess.run([str(build(library, "replay_baseline", tmp_path)), *[repr(a) if isinstance(a, float)
                                                                                else str(a) for a in args]],
                           stdin=fh, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return np.array([float.fromhex(v) for v in p.stdout.split()])


@pytest.mark.parametrize("order", [1, 2])
def test_the_c_disturbance_observer_is_the_simulated_one_to_the_last_bit(library, tmp_path, order):
    plant = fl.Plant.paper()
    dob = fl.DOB.for_plant(plant, cutoff_rad_per_s=3000.0, order=order)
    r = fl.track(plant, dob, fl.Triangle(), t_end_s=1.0, sensing=fl.Sensing(encoder_resolution_m=1e-8,
                                                                            velocity="difference"))
    u_c = _replay_baseline(library, tmp_path, r, ["dob", 1e-4, 4e4, 200.0, plant.mass_kg, 3000.0, order])
    assert len(u_c) == len(r.u_command)
    assert np.array_equal(u_c.view(np.uint64), r.u_command.view(np.uint64)), \
        f"first difference at sample {np.flatnonzero(u_c != r.u_command)[:1]}"


def test_the_c_friction_feedforward_is_the_simulated_one_to_the_last_bit(library, tmp_path):
    plant = fl.Plant.paper()
    ff = fl.FrictionFeedforward.from_plant(plant, smoothing_band_m_per_s=1e-4)
    r = fl.track(plant, ff, fl.Triangle(), t_end_s=1.0, sensing=fl.Sensing(encoder_resolution_m=1e-8,
                                                                           velocity="difference"))
    s = plant.friction.stribeck
    u_c = _replay_baseline(library, tmp_path, r, ["feedforward", 1e-4, 4e4, 200.0, plant.mass_kg, s.coulomb_n,
                                                  s.static_n, s.stribeck_velocity_m_per_s, s.shape, 0.0, 1e-4])
    assert np.array_equal(u_c.view(np.uint64), r.u_command.view(np.uint64)), \
        f"first difference at sample {np.flatnonzero(u_c != r.u_command)[:1]}"


def test_the_c_baselines_refuse_bad_gains(library, tmp_path):
    exe = build(library, "replay_baseline", tmp_path)
    for args in (["dob", "1e-4", "4e4", "200", "1", "40000", "1"],     # W beyond pi/T_s
                 ["dob", "1e-4", "4e4", "200", "0", "3000", "1"],      # no mass
                 ["dob", "1e-4", "4e4", "200", "1", "3000", "3"],      # no such order
                 ["feedforward", "1e-4", "4e4", "200", "1", "0.3", "0.2", "1e-3", "1", "0", "0"]):  # F_S < F_C
        p = subprocess.run([str(exe), *args], input="t,x,v,x_ref,v_ref,a_ref\n", capture_output=True, text=True,
                           timeout=60)
        assert p.returncode == 1 and "init:" in p.stderr, (args, p.stderr)


def _replay_single(library, tmp_path, r, args):
    stream = np.column_stack([r.time, r.x_measured, r.v_measured, r.x_ref, r.v_ref, r.a_ref])
    csv = tmp_path / "stream.csv"
    np.savetxt(csv, stream, delimiter=",", header="t,x,v,x_ref,v_ref,a_ref", comments="", fmt="%.17g")
    with csv.open() as fh:
        p = subprocess.run([str(build(library, "replay_single", tmp_path)), *[str(a) for a in args]], stdin=fh,
                           capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return np.array([float.fromhex(v) for v in p.stdout.split()]), p.stderr


def _pid_f32(r, kp, ki, kd, ts):
    """The PID in numpy float32, operation by operation as the core's PidF32 (IEEE single, no fused
    multiply-add): the bits the C ABI must give."""
    f = np.float32
    kp, ki, kd, ts = f(kp), f(ki), f(kd), f(ts)
    integral, out = f(0.0), []
    for k in range(len(r.time)):
        x, v = f(r.x_measured[k]), f(r.v_measured[k])
        e = f(r.x_ref[k]) - x
        de = f(r.v_ref[k]) - v
        integral = f(integral + f(e * ts))
        p, i, d = f(kp * e), f(ki * integral), f(kd * de)
        out.append(f(f(p + i) + d))
    return np.array(out, dtype=np.float32)


def test_the_single_precision_pid_is_ieee_single_to_the_bit(library, tmp_path):
    r = fl.track(fl.Plant.paper(), fl.PID.paper_pid(), fl.Triangle(), t_end_s=1.0,
                 sensing=fl.Sensing(encoder_resolution_m=1e-8, velocity="difference"))
    u, err = _replay_single(library, tmp_path, r, ["pid", 1e-4, 4e4, 4e5, 200.0])
    want = _pid_f32(r, 4e4, 4e5, 200.0, 1e-4)
    assert np.array_equal(u.astype(np.float32).view(np.uint32), want.view(np.uint32))
    # and it is the f64 PID to f32's rounding of the positions
    assert np.max(np.abs(u - r.u_command)) <= 2e-4 * np.abs(r.u_command).max()
    assert "nan: -6, last status -6" in err and "null: -1" in err


@pytest.mark.parametrize("kind, args, rel", [
    ("dob", [4e4, 200.0, 1.0, 3000.0, 1], 3e-4),  # measured 1.1e-4: the observer state's f32 rounding
    ("feedforward", [4e4, 200.0, 1.0, 0.2, 1.05, 9.8e-4, 0.78, 0.0, 1e-5], 1e-4),
    ("adaptive", [], 1e-3),
])
def test_the_single_precision_controllers_are_their_f64_laws(library, tmp_path, kind, args, rel):
    plant = fl.Plant.paper()
    ctrl = {"dob": fl.DOB.for_plant(plant, cutoff_rad_per_s=3000.0),
            "feedforward": fl.FrictionFeedforward.from_plant(plant),
            "adaptive": fl.AdaptiveGMS.paper()}[kind]
    r = fl.track(plant, ctrl, fl.Triangle(), t_end_s=1.0, sensing=fl.Sensing(encoder_resolution_m=1e-8,
                                                                             velocity="difference"))
    u, err = _replay_single(library, tmp_path, r, [kind, 1e-4, *args])
    assert len(u) == len(r.u_command)
    # replayed open loop on the f64 run's measurements: the force to f32's rounding
    assert np.max(np.abs(u - r.u_command)) <= rel * np.abs(r.u_command).max(), np.max(np.abs(u - r.u_command))
    assert "nan: -6" in err
