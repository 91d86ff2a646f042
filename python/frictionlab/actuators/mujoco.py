"""The identified servo inside MuJoCo (``mujoco-core`` ≥ 4 from PyPI, imported only here).

:func:`bench_xml` writes BAM's bench as MJCF: one hinge (axis y), the pendulum's mass at its length below
the axis (and the arm, a uniform rod, where it has a mass), the servo's ``armature`` as the joint's armature,
the bench's angle offset as the body's orientation, Euler integration (MuJoCo's semi-implicit Euler) at the
log's step, no joint damping or friction loss: :class:`ServoDriver` applies the servo each step from Python,
through the same core functions the replay steps with: the firmware's duty from the simulated angle, the
motor's torque, the friction budget with MuJoCo's own gravity torque (``qfrc_bias``) as the external
torque and its mass matrix as the inertia, the stopping torque clipped to the budget, all written to
``qfrc_applied`` between ``mj_step1`` and ``mj_step2``. A MuJoCo replay then equals frictionlab's
``integration = "semi-implicit"`` replay but for round-off (``tests/test_actuators_mujoco.py`` states the
bound).

Not done: the servo as a MuJoCo *plugin* in C through the C ABI (MuJoCo 4's actuator plugins would allow it;
the C ABI has no servo entry yet), so a model that runs without Python is not offered.
"""
from __future__ import annotations

import math
import numpy as np

from .. import _core
from .._errors import InputError
from .logs import ServoLog
from .servo import ServoParams, ServoReplay, _supply, motor

__all__ = ["bench_xml", "ServoDriver", "replay_mujoco", "require_mujoco"]


def require_mujoco():
    """The ``mujoco`` module, or an error saying how to install it."""
    try:
        import mujoco
    except ImportError:
        raise InputError("MuJoCo is not installed: pip install 'frictionlab[mujoco]' (mujoco-core >= 4)") from None
    return mujoco


def bench_xml(params: ServoParams, *, mass_kg: float, length_m: float, arm_mass_kg: float = 0.0,
              dt_s: float = 0.005) -> str:
    """The bench as MJCF (the module docs)."""
    for name, v in (("mass", mass_kg), ("length", length_m), ("dt", dt_s)):
        if not (v > 0) or not math.isfinite(v):
            raise InputError(f"invalid {name} = {v!r}: must be finite and > 0")
    if not (arm_mass_kg >= 0) or not math.isfinite(arm_mass_kg):
        raise InputError(f"invalid arm_mass = {arm_mass_kg!r}: must be finite and >= 0")
    m, a, l = mass_kg, arm_mass_kg, length_m
    total = m + a
    com = (m * l + a * l / 2) / total
    axis_inertia = (m + a / 3) * l * l
    # about the centre of mass (parallel axes); a point mass's own inertia is 0, MuJoCo needs > 0
    i_com = max(axis_inertia - total * com * com, 1e-12)
    off = params.values["q_offset"]
    quat = f"{math.cos(off / 2):.17g} 0 {math.sin(off / 2):.17g} 0"
    return f"""<mujoco model="frictionlab-servo-bench">
  <!-- frictionlab: BAM's pendulum bench; the servo ({params.motor}, {params.model or 'servo'}) is applied by
       frictionlab.actuators.mujoco.ServoDriver each step (motor, firmware, friction) -->
  <compiler angle="radian"/>
  <option timestep="{dt_s:.17g}" integrator="Euler" gravity="0 0 -9.80665"/>
  <worldbody>
    <body name="pendulum" quat="{quat}">
      <joint name="servo" type="hinge" axis="0 1 0" armature="{params.values['armature']:.17g}"
             damping="0" frictionloss="0"/>
      <inertial pos="0 0 {-com:.17g}" mass="{total:.17g}" diaginertia="{i_com:.17g} {i_com:.17g} {i_com:.17g}"/>
      <geom type="sphere" pos="0 0 {-l:.17g}" size="0.01" contype="0" conaffinity="0" mass="0"/>
    </body>
  </worldbody>
</mujoco>
"""


class ServoDriver:
    """Drives the servo joint of a MuJoCo model (one hinge): :meth:`step` sets the torques and steps."""

    def __init__(self, params: ServoParams, model, data, *, joint: str = "servo"):
        mj = require_mujoco()
        self.mj, self.model, self.data, self.params = mj, model, data, params
        jid = mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, joint)
        if jid < 0:
            raise InputError(f"invalid joint = {joint!r}: the model has no such joint")
        self.dof = int(model.jnt_dofadr[jid])
        self.qadr = int(model.jnt_qposadr[jid])
        self._vec = params.vector()
        self._fw = motor(params.motor).firmware
        self._full = np.zeros((model.nv, model.nv))

    def step(self, goal_rad: float, kp: float, vin_v: float, torque_enable: bool = True) -> None:
        mj, d = self.mj, self.data
        mj.mj_step1(self.model, d)
        q, w = float(d.qpos[self.qadr]), float(d.qvel[self.dof])
        mj.mj_fullM(self.model, d, self._full)
        inertia = float(self._full[self.dof, self.dof])
        external = -float(d.qfrc_bias[self.dof])
        motor_nm, friction = _core.servo_torques(self._vec, self._fw, goal_rad, kp, vin_v, bool(torque_enable), q,
                                                 w, external, inertia, float(self.model.opt.timestep))
        d.qfrc_applied[self.dof] = motor_nm + friction
        mj.mj_step2(self.model, d)


def replay_mujoco(params: ServoParams, log: ServoLog, *, arm_mass_kg: float = 0.0) -> ServoReplay:
    """``log`` replayed in MuJoCo (a resampled log: MuJoCo's step is fixed): the bench of
    :func:`bench_xml`, the first state the log's, the goal, gain and supply the log's."""
    mj = require_mujoco()
    if not log.uniform:
        raise InputError(f"invalid log {log.path}: MuJoCo steps at a fixed step; replay a resampled log (with dt)")
    model = mj.MjModel.from_xml_string(bench_xml(params, mass_kg=log.mass_kg, length_m=log.length_m,
                                                 arm_mass_kg=arm_mass_kg, dt_s=float(log.dt_s)))
    data = mj.MjData(model)
    drv = ServoDriver(params, model, data)
    vin = _supply(params, log)
    data.qpos[drv.qadr] = log.position[0]
    data.qvel[drv.dof] = log.speed[0] if np.isfinite(log.speed[0]) else 0.0
    n = log.t.size
    q, w = np.empty(n), np.empty(n)
    for i in range(n):
        q[i], w[i] = data.qpos[drv.qadr], data.qvel[drv.dof]
        if i + 1 < n:
            drv.step(log.goal_position[i], log.kp, vin[i], bool(log.torque_enable[i]))
    return ServoReplay(log, q, w)
