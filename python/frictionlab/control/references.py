"""The references a closed loop follows: each validated when made, by building its core trajectory."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence, Tuple, Union

import numpy as np

from .._core import Reference as CoreReference
from .._errors import InputError

__all__ = ["Step", "RandomSteps", "Ramp", "Triangle", "Multisine", "SpeedSweep", "Recorded", "Reference",
           "REFERENCE_T_END", "named_reference"]


class _Reference:
    """What every reference shares: it is validated when made, by building its core trajectory for a
    nominal one-second run (``_core(t_end)`` builds it for a real one)."""

    def __post_init__(self):
        self._core(1.0)


@dataclass(frozen=True)
class Step(_Reference):
    """A step to ``amplitude_m`` at ``at_s``.

    By default a point-to-point move with bounded acceleration and speed (``accel_m_per_s2``,
    ``max_speed_m_per_s``), so that ẋ_d and ẍ_d exist as the paper's design assumes (an ideal jump
    makes e_2 = κ e_1 a hundred times larger than in tracking and the gradient laws diverge).
    ``ideal=True`` gives the mathematical step (ẋ_d = ẍ_d = 0).
    """
    amplitude_m: float = 1e-4
    at_s: float = 0.0
    ideal: bool = False
    max_speed_m_per_s: float = 4e-3
    accel_m_per_s2: float = 0.1

    def _core(self, t_end):
        R = CoreReference
        if self.ideal:
            return R.step(float(self.amplitude_m), float(self.at_s))
        speed, accel = float(self.max_speed_m_per_s), float(self.accel_m_per_s2)
        if self.at_s != 0.0:
            return R.moves([0.0, float(self.amplitude_m)], float(self.at_s), speed, accel)
        return R.moves([float(self.amplitude_m)], 1e9, speed, accel)


@dataclass(frozen=True)
class RandomSteps(_Reference):
    """Seeded random levels, uniform in ±``amplitude_m``, each held ``hold_s``; reached by bounded moves
    as in :class:`Step` (``ideal=True``: jumps)."""
    amplitude_m: float = 5e-4
    hold_s: float = 0.5
    seed: int = 0
    ideal: bool = False
    max_speed_m_per_s: float = 4e-3
    accel_m_per_s2: float = 0.1

    def _core(self, t_end):
        args = (float(self.amplitude_m), float(self.hold_s), float(t_end), int(self.seed))
        if self.ideal:
            return CoreReference.random_steps(*args)
        return CoreReference.random_moves(*args, float(self.max_speed_m_per_s), float(self.accel_m_per_s2))


@dataclass(frozen=True)
class Ramp(_Reference):
    """From rest, accelerate at ``accel_m_per_s2`` to ``speed_m_per_s`` and hold it."""
    speed_m_per_s: float = 1e-4
    accel_m_per_s2: float = 0.01

    def _core(self, t_end):
        return CoreReference.ramp(float(self.speed_m_per_s), float(self.accel_m_per_s2))


@dataclass(frozen=True)
class Triangle(_Reference):
    """±``speed_m_per_s`` legs reversing every ``half_period_s``, blended at ``accel_m_per_s2``."""
    speed_m_per_s: float = 2e-3
    half_period_s: float = 0.5
    accel_m_per_s2: float = 0.1

    def _core(self, t_end):
        return CoreReference.triangle(float(self.speed_m_per_s), float(self.half_period_s),
                                        float(self.accel_m_per_s2), float(t_end))


@dataclass(frozen=True)
class Multisine(_Reference):
    """Persistently exciting: sines at ``frequencies_hz``, each of velocity amplitude ``speed_each_m_per_s``,
    seeded phases, faded in over ``fade_s``.

    The default is slow (0.11-0.37 Hz, peak speed < 4.8 mm/s, inside Ω): the speed sweeps Ω while the
    blocks slip and reverses about every 2 s, slowly enough to traverse the whole presliding branch.
    A faster multisine (0.7-4.3 Hz) reverses ~8 times a second; the lag after each reversal then
    dominates the gradient laws and the estimates drift (docs/paper-notes.md)."""
    frequencies_hz: Tuple[float, ...] = (0.11, 0.23, 0.37)
    speed_each_m_per_s: float = 1.6e-3
    fade_s: float = 0.2
    seed: int = 1

    def _core(self, t_end):
        return CoreReference.multisine([float(f) for f in self.frequencies_hz], float(self.speed_each_m_per_s),
                                         float(self.fade_s), int(self.seed))


@dataclass(frozen=True)
class SpeedSweep(_Reference):
    """A triangle wave in *velocity* between ±``max_speed_m_per_s`` with period ``period_s``: the speed
    sweeps the whole of Ω uniformly while slipping, with one reversal every half period. Starts at rest."""
    max_speed_m_per_s: float = 5e-3
    period_s: float = 4.0

    def _core(self, t_end):
        V, P = float(self.max_speed_m_per_s), float(self.period_s)
        if not (np.isfinite(V) and V > 0 and np.isfinite(P) and P > 0):
            raise InputError(f"invalid speed sweep: max_speed_m_per_s = {V} and period_s = {P} must be finite and > 0")
        t, v = [0.0, P / 4], [0.0, V]
        k = 0
        while t[-1] < t_end + P:
            t.append(t[-1] + P / 2)
            v.append(-V if k % 2 == 0 else V)
            k += 1
        return CoreReference.velocity_knots(t, v)


@dataclass(frozen=True)
class Recorded(_Reference):
    """A recorded position profile; ẋ and ẍ from a cubic spline through it (scipy)."""
    t: Sequence[float]
    x: Sequence[float]

    def __post_init__(self):
        # held as tuples of floats: a frozen dataclass compares and hashes its fields
        for name in ("t", "x"):
            try:
                object.__setattr__(self, name, tuple(float(v) for v in np.asarray(getattr(self, name), float).ravel()))
            except (TypeError, ValueError) as e:
                raise InputError(f"invalid recorded reference {name}: {e}") from None
        self._core(1.0)

    def _core(self, t_end):
        from scipy.interpolate import CubicSpline

        t = np.asarray(self.t, float)
        x = np.asarray(self.x, float)
        if t.ndim != 1 or t.shape != x.shape or len(t) < 4:
            raise InputError("invalid recorded reference: t and x must be 1-D, equally long, >= 4 samples")
        if not np.all(np.isfinite(t)) or not np.all(np.isfinite(x)) or np.any(np.diff(t) <= 0):
            raise InputError("invalid recorded reference: t must strictly increase and all samples be finite")
        cs = CubicSpline(t, x)
        return CoreReference.samples(t.tolist(), x.tolist(), cs(t, 1).tolist(), cs(t, 2).tolist())


#: The references the command line and sweeps name, with their default durations [s].
REFERENCE_T_END = {"step": 1.0, "random-step": 5.0, "ramp": 4.0, "triangle": 4.0, "multisine": 20.0}


def named_reference(name: str, seed: int = 0) -> "Reference":
    """The reference a name of :data:`REFERENCE_T_END` stands for (``seed``: the random steps' levels, the
    multisine's phases)."""
    if name not in REFERENCE_T_END:
        raise InputError(f"invalid reference = {name!r}: expected one of {', '.join(REFERENCE_T_END)}")
    return {"step": Step, "random-step": lambda: RandomSteps(seed=seed), "ramp": Ramp, "triangle": Triangle,
            "multisine": lambda: Multisine(seed=seed + 1)}[name]()



Reference = Union[Step, RandomSteps, Ramp, Triangle, Multisine, SpeedSweep, Recorded]
