"""A servo actuator as a plant: its parameters, the servo families' firmware constants, and the replay of
a log (the core's ``servo`` module does the stepping; its docs, and ``docs/actuators.md``, give the
equations).

The families' firmware constants are BAM's measurements (Duclusaud, Passault, Padois & Ly, *Extended
Friction Models for the Physics Simulation of Servo Actuators*, ICRA 2025; the Apache-2.0
``better-actuator-models`` 1.0.2, ``bam/dynamixel/actuator.py``): for the XL330 the duty is
``kp · error · (4096/2π) / (256 · 885)`` (4096 encoder counts a turn, a gain divisor of 256 observed, a
PWM limit of 885), limited to 1.0, with a firmware current limit of 1.75 A; the MX-64/106 gain 0.158 and
duty limit 0.9625, the XL-320 gain 0.05048199 and duty limit 1.0 (oscilloscope measurements). The bounds
of each family's motor constants are BAM's search bounds.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Mapping, Optional, Tuple, Union

import numpy as np

from .. import _core
from .._convert import finite_number
from .._errors import InputError, ParameterError
from ..models import MODELS, WithTerms
from ..models.friction import RegisteredModel
from ..models.axis import linear_names, rotary_names
from .logs import ServoLog, read_json_object

__all__ = ["Motor", "MOTORS", "ServoParams", "ServoReplay", "PARAMETER_NAMES", "PARAMETER_UNITS", "motor",
           "replay", "read_params"]

#: The identified parameters, in the core's order (``SERVO_PARAMETERS``), and their units.
PARAMETER_NAMES: Tuple[str, ...] = tuple(row[0] for row in _core.servo_parameters())
PARAMETER_UNITS: Dict[str, str] = {row[0]: row[1] for row in _core.servo_parameters()}


@dataclass(frozen=True)
class Motor:
    """A servo family: its firmware's constants and the range of its motor's constants."""

    name: str
    error_gain: float
    max_duty: float
    max_current_a: float
    bounds: Mapping[str, Tuple[float, float]]
    source: str

    @property
    def firmware(self) -> Tuple[float, float, float]:
        return (self.error_gain, self.max_duty, self.max_current_a)


_BAM = "BAM 1.0.2, bam/dynamixel/actuator.py"
#: The servo families the registry knows (the module docs).
MOTORS: Dict[str, Motor] = {
    "xl330": Motor("xl330", (4096 / (2 * math.pi)) / (256 * 885), 1.0, 1.75,
                   {"kt": (0.1, 3.0), "resistance": (2.0, 5.0), "armature": (1e-4, 0.05)}, _BAM),
    "mx64": Motor("mx64", 0.158, 0.9625, math.inf,
                  {"kt": (1.0, 3.0), "resistance": (1.0, 5.0), "armature": (1e-3, 0.05)}, _BAM),
    "mx106": Motor("mx106", 0.158, 0.9625, math.inf,
                   {"kt": (1.0, 3.0), "resistance": (1.0, 5.0), "armature": (1e-3, 0.05)}, _BAM),
    "xl320": Motor("xl320", 0.05048199, 1.0, math.inf,
                   {"kt": (0.25, 1.5), "resistance": (3.0, 40.0), "armature": (1e-4, 0.01)}, _BAM),
}


def motor(name: str) -> Motor:
    """The registry's family ``name``; an unknown one is an error naming the known."""
    try:
        return MOTORS[str(name).lower()]
    except KeyError:
        raise InputError(f"invalid motor = {name!r}: the registry knows {', '.join(sorted(MOTORS))}") from None


# BAM's parameter names, as its files write them, to the core's
_FROM_BAM = {"kt": "kt", "R": "resistance", "armature": "armature", "q_offset": "q_offset",
             "friction_base": "coulomb", "friction_stribeck": "stribeck", "dtheta_stribeck": "stribeck_speed",
             "alpha": "stribeck_exponent", "friction_viscous": "viscous", "load_friction_motor": "load_motor",
             "load_friction_external": "load_external", "load_friction_motor_stribeck": "load_motor_stribeck",
             "load_friction_external_stribeck": "load_external_stribeck",
             "load_friction_motor_quad": "quad_motor", "load_friction_external_quad": "quad_external"}
_DEFAULTS = {name: 0.0 for name in PARAMETER_NAMES}
_DEFAULTS.update(stribeck_speed=1.0, stribeck_exponent=1.0)


@dataclass(frozen=True)
class ServoParams:
    """A servo's identified parameters (every one of :data:`PARAMETER_NAMES`), its family, and how it
    was obtained; its replay options (``integration``, ``substeps``, ``supply``) are part of the model,
    since the parameters were fitted under them."""

    motor: str
    values: Mapping[str, float]
    model: str = ""
    integration: str = "semi-implicit"
    substeps: int = 1
    supply: str = "log"
    #: A registry model beside the servo's own friction (rotary: its fields' linear names read as N·m,
    #: rad, N·m·s/rad): its torque from its states, the servo's budget (the load-dependent level and
    #: whatever Coulomb, Stribeck and viscous levels ``values`` keep) clipped beside it (the sim crate's
    #: ``replay_servo_with_model_into``: ``docs/actuators.md``, "A dynamic model beside the budget").
    friction: Optional[RegisteredModel] = None
    meta: Mapping[str, object] = field(default_factory=dict, compare=False)

    def __post_init__(self):
        motor(self.motor)
        unknown = sorted(set(self.values) - set(PARAMETER_NAMES))
        if unknown:
            raise InputError(f"invalid servo parameters: unknown {', '.join(unknown)} (known: "
                             f"{', '.join(PARAMETER_NAMES)})")
        full = dict(_DEFAULTS)
        for k, v in self.values.items():
            full[k] = finite_number(k, v)
        object.__setattr__(self, "values", full)
        if self.integration not in ("semi-implicit", "bam"):
            raise InputError(f"invalid integration = {self.integration!r}: expected semi-implicit or bam")
        if self.supply not in ("log", "entries"):
            raise InputError(f"invalid supply = {self.supply!r}: expected log (the log's vin) or entries "
                             "(each entry's input_volts)")
        if not isinstance(self.substeps, int) or self.substeps < 1:
            raise InputError(f"invalid substeps = {self.substeps!r}: an integer >= 1")
        if self.friction is not None and not isinstance(self.friction, RegisteredModel):
            raise InputError(f"invalid friction = {self.friction!r}: a model of the registry "
                             f"({', '.join(MODELS)}) or None")
        if self.friction is not None and self.friction.kind == "static":
            raise InputError("invalid friction: model 'static' has no states; the servo's own coulomb, "
                             "stribeck and viscous values are that model (a model beside them: "
                             f"{', '.join(k for k in MODELS if k != 'static')})")
        _core.servo_check(self.vector(), motor(self.motor).firmware)  # the core's own checks, named

    def vector(self) -> np.ndarray:
        return np.array([self.values[k] for k in PARAMETER_NAMES])

    def with_values(self, values: Mapping[str, float], **changes) -> "ServoParams":
        return ServoParams(self.motor, {**self.values, **values}, **{
            "model": self.model, "integration": self.integration, "substeps": self.substeps,
            "supply": self.supply, "friction": self.friction, "meta": self.meta, **changes})

    def to_dict(self) -> dict:
        d = {"kind": "servo", "motor": self.motor, "model": self.model, "integration": self.integration,
             "substeps": self.substeps, "supply": self.supply,
             "parameters": {k: self.values[k] for k in PARAMETER_NAMES},
             "units": {k: PARAMETER_UNITS[k] for k in PARAMETER_NAMES}}
        if self.friction is not None:
            d["friction"] = rotary_names(self.friction.to_dict())
        return {**d, **dict(self.meta)}

    def save(self, path: Union[str, Path]) -> Path:
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=2) + "\n")
        return path

    @classmethod
    def from_bam(cls, d: Mapping[str, object], *, source: str = "") -> "ServoParams":
        """BAM's parameter file (``kt``, ``R``, ``friction_base``, …, ``model``, ``actuator``), integrated as
        BAM integrates it."""
        values: Dict[str, float] = {}
        for k, v in d.items():
            if k in _FROM_BAM:
                values[_FROM_BAM[k]] = finite_number(f"{source or 'params'}: {k}", v)
        if "load_friction_base" in d:  # M3/M4's one load coefficient: k_m = k_e
            values["load_motor"] = values["load_external"] = finite_number("load_friction_base",
                                                                           d["load_friction_base"])
        if "load_friction_stribeck" in d:
            values["load_motor_stribeck"] = values["load_external_stribeck"] = finite_number(
                "load_friction_stribeck", d["load_friction_stribeck"])
        return cls(str(d.get("actuator", "xl330")), values, model=f"bam-{d.get('model', '?')}", integration="bam",
                   meta={"source": source} if source else {})


def read_params(path: Union[str, Path]) -> ServoParams:
    """A parameter file: frictionlab's (``"kind": "servo"``, as :meth:`ServoParams.save` writes it) or
    BAM's (``kt``, ``R``, … at the top level)."""
    path = Path(path)
    d = read_json_object(path, "a servo's parameters are a JSON object")
    if d.get("kind") == "servo":
        missing = [k for k in ("motor", "parameters") if k not in d]
        if missing:
            raise InputError(f"invalid {path}: missing {', '.join(missing)}")
        meta = {k: v for k, v in d.items() if k not in ("kind", "motor", "model", "integration", "substeps",
                                                        "supply", "parameters", "units", "friction")}
        return ServoParams(d["motor"], d["parameters"], model=str(d.get("model", "")),
                           integration=d.get("integration", "semi-implicit"), substeps=d.get("substeps", 1),
                           supply=d.get("supply", "log"), friction=_friction(d.get("friction"), path), meta=meta)
    if "kt" in d and "R" in d:
        return ServoParams.from_bam(d, source=path.name)
    raise InputError(f"invalid {path}: neither frictionlab's servo parameters (kind = servo) nor BAM's (kt, R, …)")


def _friction(f, path: Path) -> Optional[RegisteredModel]:
    """A parameter file's ``friction`` table (rotary names) as the registry's model, or None."""
    if f is None:
        return None
    where = f"{path}: friction"
    if not isinstance(f, dict) or f.get("model") not in MODELS:
        got = f.get("model") if isinstance(f, dict) else f
        raise InputError(f"invalid {where}: model = {got!r}; expected one of {', '.join(MODELS)}")
    try:
        f = linear_names(f, "rotary", where)
        return WithTerms.from_dict(f, where) if "terms" in f else MODELS[f["model"]].from_dict(f, where)
    except ParameterError as e:
        raise ParameterError(f"{where}: {e}") from None


@dataclass(frozen=True)
class ServoReplay:
    """One log replayed: the simulated angle and speed at the entries' times, and the score."""

    log: ServoLog
    q: np.ndarray
    omega: np.ndarray

    @property
    def error(self) -> np.ndarray:
        return self.q - self.log.position

    @property
    def mae(self) -> float:
        """BAM's score: the mean absolute difference of simulated and logged angle [rad]."""
        return float(np.mean(np.abs(self.error)))


def _supply(params: ServoParams, log: ServoLog) -> np.ndarray:
    if params.supply == "log":
        return np.full(log.t.size, log.vin_v)
    v = log.input_volts
    if not np.all(np.isfinite(v)):
        raise InputError(f"invalid {log.path}: supply = entries needs every entry's input_volts")
    return v


def replay(params: ServoParams, log: ServoLog, *, arm_mass_kg: float = 0.0, external_nm=None,
           vector: Optional[np.ndarray] = None) -> ServoReplay:
    """``log`` simulated from its first state under its goal positions, torque enables and supply voltage
    (``params.supply``), on its own clock; ``external_nm`` (one value per entry, held over its interval) is
    an external torque beside the pendulum's gravity (a load that is not BAM's bench: give the log
    ``mass`` 0 and the load's inertia through ``arm_mass_kg``, or its torque here); ``vector`` replaces the
    parameters' values (the identification's inner loop)."""
    if log.motor.lower() != params.motor:
        raise InputError(f"invalid log {log.path}: its motor is {log.motor!r}, the parameters' {params.motor!r}")
    inertia = (log.mass_kg + arm_mass_kg / 3.0) * log.length_m ** 2
    gravity = (log.mass_kg + arm_mass_kg / 2.0) * 9.80665 * log.length_m
    speed0 = log.speed[0] if np.isfinite(log.speed[0]) else 0.0
    q, w = _core.servo_replay(params.vector() if vector is None else vector, motor(params.motor).firmware,
                              (inertia, gravity), log.t, log.goal_position, log.torque_enable,
                              _supply(params, log), log.kp, float(log.position[0]), float(speed0),
                              params.integration, params.substeps,
                              None if external_nm is None else np.ascontiguousarray(external_nm, dtype=float),
                              None if params.friction is None else params.friction._handle)
    return ServoReplay(log, q, w)

