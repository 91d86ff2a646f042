"""A servo's logs as they come: BAM's JSON log format (Duclusaud, Passault, Padois & Ly, *Extended
Friction Models for the Physics Simulation of Servo Actuators*, ICRA 2025; the Apache-2.0
`better-actuator-models` package's recorder), read and checked.

A log is one run of the servo's own position loop on a bench: top-level ``mass`` [kg] and ``length``
[m] of the pendulum it holds, the firmware gain ``kp``, the supply ``vin`` [V], the ``motor`` family,
the ``trajectory``'s name, and (in logs BAM resampled) the fixed step ``dt`` [s]; then ``entries``,
each with ``timestamp`` [s], ``position`` [rad], ``speed`` [rad/s], ``goal_position`` [rad],
``input_volts`` [V], ``torque_enable``, ``load`` and ``temp`` [°C]. Other fields are ignored.

* **Timestamps**: as recorded (a host polling the servo: irregular, about 190-250 Hz) or resampled;
  they must increase strictly. :attr:`ServoLog.uniform` says which.
* **Torque off**: where ``torque_enable`` is false the servo is limp (no motor torque: gravity and
  friction alone, BAM's ``lift_and_drop`` falls for two thirds of its log); :meth:`ServoLog.torque_off`
  gives those segments.
* **What ``load`` holds**: in logs as the older recorder wrote them it is the servo's Present PWM
  register read as an unsigned 16-bit number (0 to 885 is 0 to full duty forward; a value above 32,767
  is a negative one, value − 65,536); :attr:`ServoLog.duty` converts it to a duty ratio in [−1, 1].
  A resampled log (one with ``dt``) interpolated straight across that wrap, so its ``load`` is not a
  duty: :attr:`ServoLog.duty` refuses it, naming why. Newer recorders write the duty ratio itself
  (values within [−1, 1]), which is taken as it is. Neither is a torque.
"""
from __future__ import annotations

import gzip
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from .._convert import finite_number
from .._errors import InputError

__all__ = ["BUNDLED", "ServoLog", "read_servo_log", "read_servo_logs", "hold_out_kp", "PWM_FULL_SCALE", "ENTRY_FIELDS",
           "LOG_FIELDS"]

#: The fields a log must have at its top level, and those of each entry, to be replayed.
LOG_FIELDS = ("mass", "length", "kp", "vin", "motor")
ENTRY_FIELDS = ("timestamp", "position", "goal_position", "torque_enable")
#: The entries' optional fields (NaN where a log leaves one out).
OPTIONAL_ENTRY_FIELDS = ("speed", "input_volts", "load", "temp")
#: The XL330 bench's logs shipped with frictionlab (BAM's, Apache-2.0: ``data/bam-xl330/README.md``):
#: ``BUNDLED / "processed"`` (BAM's resampling, 5 ms), ``BUNDLED / "raw"`` (as recorded), ``BUNDLED / "params"``.
BUNDLED = Path(__file__).resolve().parent.parent / "data" / "bam-xl330"
#: The Present PWM register's full duty (a Dynamixel XL330's PWM limit, its default 885).
PWM_FULL_SCALE = 885.0


@dataclass(frozen=True)
class ServoLog:
    """One log (the module docs): the bench's constants and the entries as arrays."""

    path: str
    motor: str
    trajectory: str
    mass_kg: float
    length_m: float
    kp: float
    vin_v: float
    dt_s: Optional[float]
    t: np.ndarray
    position: np.ndarray
    speed: np.ndarray
    goal_position: np.ndarray
    input_volts: np.ndarray
    torque_enable: np.ndarray
    load: np.ndarray
    temp: np.ndarray
    meta: Dict[str, object] = field(default_factory=dict, compare=False)

    @property
    def name(self) -> str:
        """The log's file name without ``.json`` or ``.json.gz``."""
        n = Path(self.path).name
        for ext in (".json.gz", ".json"):
            if n.endswith(ext):
                return n[: -len(ext)]
        return n

    @property
    def uniform(self) -> bool:
        """Whether the log is on a fixed step (BAM's resampling): it has ``dt`` and its steps are it."""
        return self.dt_s is not None and bool(np.allclose(np.diff(self.t), self.dt_s, rtol=1e-6, atol=1e-9))

    @property
    def duration_s(self) -> float:
        return float(self.t[-1] - self.t[0])

    def torque_off(self) -> List[Tuple[int, int]]:
        """The segments ``[start, end)`` (entry indices) where the torque is off."""
        off = ~self.torque_enable
        edges = np.flatnonzero(np.diff(np.concatenate([[False], off, [False]]).astype(int)))
        return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2])]

    @property
    def duty(self) -> np.ndarray:
        """The duty ratio the servo applied, in [−1, 1], from ``load`` (the module docs)."""
        load = self.load
        if np.all(np.isnan(load)):
            raise InputError(f"invalid {self.path}: its entries have no load")
        finite = load[np.isfinite(load)]
        if np.all(np.abs(finite) <= 1.0 + 1e-9):
            return load.copy()  # a newer recorder's duty ratio
        if self.dt_s is not None:
            raise InputError(f"invalid {self.path}: its load is the Present PWM register resampled across its "
                             f"16-bit wrap ({int(np.sum((finite > 2000) & (finite < 63000)))} samples between 2,000 "
                             f"and 63,000): not a duty; read the log as recorded (raw) instead")
        signed = np.where(load > 32767, load - 65536.0, load)
        return signed / PWM_FULL_SCALE


def _number(path, name, v, *, positive=False, nonnegative=False) -> float:
    return finite_number(f"{path}: {name}", v, positive=positive, non_negative=nonnegative)


def read_json_object(path: Path, what: str) -> dict:
    """A JSON object from ``path`` (gzip-compressed if it ends in ``.gz``), or an InputError naming the file
    and what is wrong (unreadable, not JSON, not an object: ``what`` says what it should be)."""
    try:
        d = json.loads(gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_text())
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror or e}") from None
    except json.JSONDecodeError as e:
        raise InputError(f"invalid {path}: not JSON ({e.msg} at line {e.lineno})") from None
    if not isinstance(d, dict):
        raise InputError(f"invalid {path}: {what}")
    return d


def read_servo_log(path: Union[str, Path]) -> ServoLog:
    """One log file (the module docs), checked: every field its replay needs present (named when not),
    the numbers finite, the supply voltage, the gain and the mass's length > 0, the timestamps
    increasing."""
    path = Path(path)
    d = read_json_object(path, f"a log is a JSON object with {', '.join(LOG_FIELDS)} and entries")
    missing = [k for k in LOG_FIELDS + ("entries",) if k not in d]
    if missing:
        raise InputError(f"invalid {path}: missing {', '.join(missing)} (a log has {', '.join(LOG_FIELDS)} and "
                         f"entries)")
    entries = d["entries"]
    if not isinstance(entries, list) or len(entries) < 2:
        raise InputError(f"invalid {path}: entries must be a list of at least 2 entries")
    cols: Dict[str, list] = {k: [] for k in ENTRY_FIELDS + OPTIONAL_ENTRY_FIELDS}
    for i, e in enumerate(entries):
        if not isinstance(e, dict):
            raise InputError(f"invalid {path}: entry {i} is not an object")
        gone = [k for k in ENTRY_FIELDS if k not in e]
        if gone:
            raise InputError(f"invalid {path}: entry {i} has no {', '.join(gone)} (each entry needs "
                             f"{', '.join(ENTRY_FIELDS)})")
        for k in ENTRY_FIELDS + OPTIONAL_ENTRY_FIELDS:
            v = e.get(k)
            if k == "torque_enable":
                if not isinstance(v, (bool, int)):
                    raise InputError(f"invalid {path}: entry {i}'s torque_enable = {v!r} must be true or false")
                cols[k].append(bool(v))
            elif v is None and k in OPTIONAL_ENTRY_FIELDS:
                cols[k].append(math.nan)
            else:
                cols[k].append(_number(path, f"entry {i}'s {k}", v))
    t = np.asarray(cols["timestamp"])
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise InputError(f"invalid {path}: timestamps must increase: entry {i}'s {t[i]!r} s follows "
                         f"{t[i - 1]!r} s")
    dt = d.get("dt")
    return ServoLog(
        path=str(path), motor=str(d["motor"]), trajectory=str(d.get("trajectory", "")),
        mass_kg=_number(path, "mass", d["mass"], nonnegative=True),
        length_m=_number(path, "length", d["length"], nonnegative=True),
        kp=_number(path, "kp", d["kp"], positive=True), vin_v=_number(path, "vin", d["vin"], positive=True),
        dt_s=None if dt is None else _number(path, "dt", dt, positive=True), t=t,
        position=np.asarray(cols["position"]), speed=np.asarray(cols["speed"]),
        goal_position=np.asarray(cols["goal_position"]), input_volts=np.asarray(cols["input_volts"]),
        torque_enable=np.asarray(cols["torque_enable"], dtype=bool), load=np.asarray(cols["load"]),
        temp=np.asarray(cols["temp"]), meta={k: v for k, v in d.items() if k != "entries"})


def read_servo_logs(folder: Union[str, Path]) -> List[ServoLog]:
    """Every ``*.json`` (or gzip-compressed ``*.json.gz``) log of ``folder``, in file-name order (a folder
    without one is an error)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"invalid logs = {str(folder)!r}: not a folder")
    files = sorted(list(folder.glob("*.json")) + list(folder.glob("*.json.gz")))
    if not files:
        raise InputError(f"invalid logs = {str(folder)!r}: no *.json log in it")
    return [read_servo_log(f) for f in files]


def hold_out_kp(logs: Sequence[ServoLog], kp: float) -> Tuple[List[ServoLog], List[ServoLog]]:
    """(the logs to fit, the logs with gain ``kp`` held out), as BAM's ``--validation_kp``; a gain no log
    has is an error naming the ones they have."""
    kps = sorted({g.kp for g in logs})
    held = [g for g in logs if g.kp == kp]
    if not held:
        raise InputError(f"invalid validation kp = {kp!r}: no log has it (the logs' kp: "
                         f"{', '.join(f'{k:g}' for k in kps)})")
    return [g for g in logs if g.kp != kp], held
