"""The servo bench inside MuJoCo (frictionlab.actuators.mujoco) against frictionlab's own replay."""
import numpy as np
import pytest

from frictionlab.actuators import logs as servo_logs
from frictionlab.actuators.servo import read_params, replay

mujoco = pytest.importorskip("mujoco", reason="MuJoCo (mujoco-core >= 4) is not installed")

from frictionlab.actuators.mujoco import bench_xml, replay_mujoco  # noqa: E402

#: MuJoCo's replay against frictionlab's: the bench's point mass has to be given a centroidal inertia
#: (1e-12 kg m^2, MuJoCo refuses 0), 1.5e-10 of the total, which is all that separates them
TOLERANCE_RAD = 1e-8


@pytest.mark.parametrize("model", ["m3", "m6"])
def test_mujoco_replays_every_log_as_frictionlab_does(model):
    params = read_params(servo_logs.BUNDLED / "params" / f"{model}.json").with_values({}, integration="semi-implicit")
    worst = 0.0
    for g in servo_logs.read_servo_logs(servo_logs.BUNDLED / "processed"):
        worst = max(worst, float(np.max(np.abs(replay_mujoco(params, g).q - replay(params, g).q))))
    assert worst < TOLERANCE_RAD


def test_the_bench_has_the_logs_pendulum():
    params = read_params(servo_logs.BUNDLED / "params" / "m3.json")
    m = mujoco.MjModel.from_xml_string(bench_xml(params, mass_kg=0.49, length_m=0.1, arm_mass_kg=0.02))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    full = np.zeros((1, 1))
    mujoco.mj_fullM(m, d, full)
    assert full[0, 0] == pytest.approx((0.49 + 0.02 / 3) * 0.01 + params.values["armature"], rel=1e-9)
    # gravity at the bench's offset: -(m + m_arm/2) g l sin(q_offset)
    assert -d.qfrc_bias[0] == pytest.approx(-(0.49 + 0.01) * 9.80665 * 0.1 * np.sin(params.values["q_offset"]),
                                            rel=1e-9)


@pytest.fixture(scope="module")
def plugin(tmp_path_factory):
    """The C plugin (examples/mujoco/servo_plugin.c) built as its header says, against the C ABI's static
    library and the MuJoCo wheel's headers and library."""
    import os
    import shutil
    import subprocess
    from pathlib import Path

    if shutil.which("cc") is None or shutil.which("cargo") is None:
        pytest.skip("the plugin needs a C compiler and cargo")
    root = Path(__file__).resolve().parents[1]
    subprocess.run(["cargo", "build", "-p", "frictionlab-ffi", "--release", "--locked", "--quiet"], cwd=root,
                   check=True, timeout=1800)
    lib = Path(os.environ.get("CARGO_TARGET_DIR", root / "target")) / "release" / "libfrictionlab_ffi.a"
    mj = Path(mujoco.__file__).parent
    out = tmp_path_factory.mktemp("plugin") / "libfrictionlab_servo.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-Werror", "-I", str(mj / "include"), "-I",
                    str(root / "crates" / "frictionlab-ffi" / "include"), str(root / "examples" / "mujoco" /
                    "servo_plugin.c"), str(lib), "-L", str(mj), f"-l:{next(mj.glob('libmujoco.so.*')).name}",
                    f"-Wl,-rpath,{mj}", "-lm", "-lpthread", "-ldl", "-o", str(out)], check=True, timeout=300)
    return out


#: The C plugin's replay against frictionlab's (measured: 6.0e-10 rad over the 16 logs, M6)
PLUGIN_TOLERANCE_RAD = 1e-8


@pytest.mark.parametrize("model", ["m3", "m6"])
def test_the_c_plugin_replays_every_log_as_frictionlab_does(plugin, model):
    params = read_params(servo_logs.BUNDLED / "params" / f"{model}.json").with_values({}, integration="semi-implicit")
    worst = 0.0
    for g in servo_logs.read_servo_logs(servo_logs.BUNDLED / "processed"):
        worst = max(worst, float(np.max(np.abs(replay_mujoco(params, g, plugin_library=plugin).q -
                                               replay(params, g).q))))
    assert 0.0 < worst < PLUGIN_TOLERANCE_RAD


def test_the_c_plugin_refuses_bad_parameters(plugin, capfd):
    """A value out of its range, or a parameter left out, fails the model's compilation; MuJoCo's warning
    (on standard error, and to MuJoCo's warning handler) names the config key and the value."""
    from frictionlab.actuators.mujoco import load_plugin

    load_plugin(plugin)
    params = read_params(servo_logs.BUNDLED / "params" / "m3.json")
    xml = bench_xml(params, mass_kg=0.5, length_m=0.1, plugin=True)
    model = mujoco.MjModel.from_xml_string(xml)
    mujoco.MjData(model)  # the good one makes its data
    bad = xml.replace(f'key="resistance" value="{params.values["resistance"]:.17g}"', 'key="resistance" value="-1"')
    assert bad != xml
    missing = xml.replace(f'<config key="kt" value="{params.values["kt"]:.17g}"/>', "")
    duty = xml.replace('key="max_duty" value="1"', 'key="max_duty" value="1.5"')
    geared = xml.replace('instance="servo"/>', 'instance="servo" gear="2"/>')
    assert len({xml, bad, missing, duty, geared}) == 5
    for text, message in [(bad, "config resistance = -1 is out of its range"),
                          (missing, "config kt is missing or not a finite number"),
                          (duty, "config max_duty = 1.5 is out of its range"),
                          (geared, "actuator 0 has gear 2; the servo's torques are at its output (gear 1)")]:
        capfd.readouterr()
        with pytest.raises(ValueError, match="plugin->init failed"):
            mujoco.MjModel.from_xml_string(text)
        assert f"frictionlab.servo: {message}" in capfd.readouterr().err


def test_the_command_writes_the_plugin_bench(plugin, tmp_path):
    """``frictionlab actuator mujoco --plugin`` writes a model MuJoCo compiles with the plugin loaded."""
    from frictionlab.actuators.mujoco import load_plugin
    from frictionlab.cli import main

    out = tmp_path / "bench.xml"
    assert main(["actuator", "mujoco", "--params", str(servo_logs.BUNDLED / "params" / "m3.json"), "--out", str(out),
                 "--plugin", "--kp", "800"]) == 0
    load_plugin(plugin)
    model = mujoco.MjModel.from_xml_path(str(out))
    data = mujoco.MjData(model)
    assert model.nu == 1 and list(data.plugin_state[:2]) == [800.0, 7.4]
    data.ctrl[0] = 0.5
    for _ in range(200):
        mujoco.mj_step(model, data)
    assert 0.3 < data.qpos[0] < 0.7  # the servo holds the pendulum near its goal
