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
