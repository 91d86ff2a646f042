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

**As a plugin** (``plugin=True``): the same servo as MuJoCo 4's actuator plugin ``frictionlab.servo``, in C
through frictionlab's C ABI (``examples/mujoco/servo_plugin.c``: ``fl_servo_torques``, the core's code), so that
a model runs without Python (MuJoCo's ``simulate``, a C++ training loop, MJX aside). The XML carries the
parameters as the instance's config; the actuator's control is the goal angle, the instance's three plugin
states the gain, the supply and the torque enable. :func:`replay_mujoco` with ``plugin_library`` runs a log
through it; the library is built as the C file's header says (a C compiler and cargo: ``docs/actuators.md``).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Tuple

import numpy as np

from .. import _core
from .._errors import InputError
from .logs import ServoLog
from .servo import PARAMETER_NAMES, ServoParams, ServoReplay, _supply, motor

__all__ = ["bench_xml", "ServoDriver", "replay_mujoco", "require_mujoco", "load_plugin", "PLUGIN"]


def require_mujoco():
    """The ``mujoco`` module, or an error saying how to install it."""
    try:
        import mujoco
    except ImportError:
        raise InputError("MuJoCo is not installed: pip install 'frictionlab[mujoco]' (mujoco-core >= 4)") from None
    return mujoco


#: The plugin's name (``examples/mujoco/servo_plugin.c``).
PLUGIN = "frictionlab.servo"


def _plugin_xml(params: ServoParams, kp: float, vin_v: float) -> Tuple[str, str]:
    """The ``<extension>`` of the plugin's instance (every parameter as its config) and its actuator."""
    gain, duty, current = motor(params.motor).firmware
    config = {**{k: params.values[k] for k in PARAMETER_NAMES}, "error_gain": gain, "max_duty": duty, "kp": kp,
              "vin": vin_v}
    if math.isfinite(current):
        config["max_current"] = current
    lines = "\n".join(f'        <config key="{k}" value="{float(v):.17g}"/>' for k, v in config.items())
    extension = (f'  <extension>\n    <plugin plugin="{PLUGIN}">\n      <instance name="servo">\n{lines}\n'
                 '      </instance>\n    </plugin>\n  </extension>\n')
    actuator = (f'  <actuator>\n    <plugin name="servo" joint="servo" plugin="{PLUGIN}" instance="servo"/>\n'
                '  </actuator>\n')
    return extension, actuator


def bench_xml(params: ServoParams, *, mass_kg: float, length_m: float, arm_mass_kg: float = 0.0,
              dt_s: float = 0.005, plugin: bool = False, kp: float = 400.0, vin_v: float = 7.4) -> str:
    """The bench as MJCF (the module docs); ``plugin``: the servo as the ``frictionlab.servo`` actuator, its
    gain and supply at a reset ``kp`` and ``vin_v``."""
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
    if params.friction is not None:
        raise InputError(f"invalid params: a {params.friction.kind} model beside the budget has states the MuJoCo "
                         "bench does not integrate (the budget's servo only)")
    off = params.values["q_offset"]
    quat = f"{math.cos(off / 2):.17g} 0 {math.sin(off / 2):.17g} 0"
    if plugin:
        for name, v in (("kp", kp), ("vin", vin_v)):
            if not (v > 0) or not math.isfinite(v):
                raise InputError(f"invalid {name} = {v!r}: must be finite and > 0")
        extension, actuator = _plugin_xml(params, kp, vin_v)
        how = f"the actuator plugin {PLUGIN} (examples/mujoco/servo_plugin.c)"
    else:
        extension = actuator = ""
        how = "frictionlab.actuators.mujoco.ServoDriver each step"
    return f"""<mujoco model="frictionlab-servo-bench">
  <!-- frictionlab: BAM's pendulum bench; the servo ({params.motor}, {params.model or 'servo'}) is applied by
       {how} (motor, firmware, friction) -->
{extension}  <compiler angle="radian"/>
  <option timestep="{dt_s:.17g}" integrator="Euler" gravity="0 0 -9.80665"/>
  <worldbody>
    <body name="pendulum" quat="{quat}">
      <joint name="servo" type="hinge" axis="0 1 0" armature="{params.values['armature']:.17g}"
             damping="0" frictionloss="0"/>
      <inertial pos="0 0 {-com:.17g}" mass="{total:.17g}" diaginertia="{i_com:.17g} {i_com:.17g} {i_com:.17g}"/>
      <geom type="sphere" pos="0 0 {-l:.17g}" size="0.01" contype="0" conaffinity="0" mass="0"/>
    </body>
  </worldbody>
{actuator}</mujoco>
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


_LOADED: set = set()


def load_plugin(path) -> None:
    """Loads the plugin library at ``path`` into MuJoCo (once per path); a missing file is named."""
    mj = require_mujoco()
    path = Path(path).resolve()
    if not path.is_file():
        raise InputError(f"invalid plugin library {path}: no such file (build it: examples/mujoco/servo_plugin.c)")
    if str(path) not in _LOADED:
        mj.mj_loadPluginLibrary(str(path))
        _LOADED.add(str(path))


def replay_mujoco(params: ServoParams, log: ServoLog, *, arm_mass_kg: float = 0.0,
                  plugin_library=None) -> ServoReplay:
    """``log`` replayed in MuJoCo (a resampled log: MuJoCo's step is fixed): the bench of
    :func:`bench_xml`, the first state the log's, the goal, gain and supply the log's; the servo applied by
    :class:`ServoDriver`, or by the C plugin in ``plugin_library`` (:func:`load_plugin`)."""
    mj = require_mujoco()
    if not log.uniform:
        raise InputError(f"invalid log {log.path}: MuJoCo steps at a fixed step; replay a resampled log (with dt)")
    vin = _supply(params, log)
    if plugin_library is not None:
        load_plugin(plugin_library)
    model = mj.MjModel.from_xml_string(bench_xml(params, mass_kg=log.mass_kg, length_m=log.length_m,
                                                 arm_mass_kg=arm_mass_kg, dt_s=float(log.dt_s),
                                                 plugin=plugin_library is not None, kp=log.kp, vin_v=float(vin[0])))
    data = mj.MjData(model)
    jid = mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, "servo")
    qadr, dof = int(model.jnt_qposadr[jid]), int(model.jnt_dofadr[jid])
    data.qpos[qadr] = log.position[0]
    data.qvel[dof] = log.speed[0] if np.isfinite(log.speed[0]) else 0.0
    if plugin_library is None:
        drv = ServoDriver(params, model, data)

        def step(i):
            drv.step(log.goal_position[i], log.kp, vin[i], bool(log.torque_enable[i]))
    else:
        state = data.plugin_state[model.plugin_stateadr[0]:model.plugin_stateadr[0] + 3]

        def step(i):
            data.ctrl[0] = log.goal_position[i]
            state[:] = (log.kp, vin[i], 1.0 if log.torque_enable[i] else 0.0)
            mj.mj_step(model, data)
    n = log.t.size
    q, w = np.empty(n), np.empty(n)
    for i in range(n):
        q[i], w[i] = data.qpos[qadr], data.qvel[dof]
        if i + 1 < n:
            step(i)
    return ServoReplay(log, q, w)
