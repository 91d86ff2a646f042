"""The loop a drive runs: what the controller measures (:class:`Sensing`), what the plant feels of its
command (:class:`Actuation`), and whether the sampled linear loop can be stable at all
(:func:`sampled_loop_poles`). The model and its numbers: docs/real-loop.md.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Optional

import numpy as np

from .._core import Actuation as CoreActuation, Sensing as CoreSensing
from .._errors import InputError

__all__ = ["Sensing", "Actuation", "sampled_loop_poles"]


@dataclass(frozen=True)
class Sensing:
    """What the controller measures of the plant's motion (default: the truth, exactly).

    ``encoder_resolution_m``: the position is quantised to this [m] (0: continuous); precision stages
    have 1-10 nm. ``position_noise_m``: Gaussian noise of this standard deviation [m] is added first,
    seeded by ``seed``. ``velocity``: ``"exact"`` (the plant's, simulation only), ``"difference"``
    (the backward difference of the measured position, quantum q/Ts), ``"averaged"`` (the difference of
    two-sample means, ``(x_k - x_{k-2}) / (2 Ts)``, the EMPS benchmark's drive), or ``"filtered"`` (the
    backward difference through a first-order low-pass at ``velocity_cutoff_hz``). Every controller, the
    adaptive one's switching logic and estimator included, sees only these.
    """
    encoder_resolution_m: float = 0.0
    position_noise_m: float = 0.0
    velocity: Literal["exact", "difference", "averaged", "filtered"] = "exact"
    velocity_cutoff_hz: float = 1000.0
    seed: int = 0

    def __post_init__(self):
        self._core()

    def _core(self) -> "CoreSensing":
        return CoreSensing(encoder_resolution_m=float(self.encoder_resolution_m),
                             position_noise_m=float(self.position_noise_m), velocity=str(self.velocity),
                             velocity_cutoff_hz=float(self.velocity_cutoff_hz), seed=int(self.seed))


@dataclass(frozen=True)
class Actuation:
    """What the plant feels of the controller's command (default: all of it, at once).

    The command is quantised to ``force_resolution_n`` [N] (0: continuous; a DAC or a current
    loop), saturated at ``|u| <= u_max_n`` [N] (None: no limit), and applied ``delay_samples`` samples
    later (a whole number; 0 N until the first command arrives).
    """
    delay_samples: int = 0
    u_max_n: Optional[float] = None
    force_resolution_n: float = 0.0

    def __post_init__(self):
        d = self.delay_samples
        if isinstance(d, bool) or not float(d).is_integer():
            raise InputError(f"invalid delay_samples = {d!r}: a delay is a whole number of samples")
        if d < 0:
            raise InputError(f"invalid delay_samples = {d!r}: must be >= 0")
        self._core()

    def _core(self) -> "CoreActuation":
        return CoreActuation(delay_samples=int(self.delay_samples),
                               u_max_n=float("inf") if self.u_max_n is None else float(self.u_max_n),
                               force_resolution_n=float(self.force_resolution_n))



def sampled_loop_poles(mass_kg: float, kp: float, kd: float, ki: float, sample_s: float,
                       delay_samples: int = 0) -> np.ndarray:
    """The poles of the sampled linear loop: the mass alone (friction left out) under
    ``u = -kp x - kd v - ki ∫x dt`` from the exact state, a zero-order hold over ``sample_s`` and
    ``delay_samples`` whole samples of delay. The loop is stable when every pole is inside the unit
    circle. (The integral is the backward-Euler sum the PID accumulates.)

    >>> import numpy as np
    >>> bool(np.max(np.abs(sampled_loop_poles(1.0, 4e4, 200.0, 4e5, 1e-4))) < 1)   # eq. (50) at 10 kHz
    True
    >>> round(float(np.max(np.abs(sampled_loop_poles(1.0, 40001.0, 400.0, 0.0, 1e-2)))), 2)  # eq. (20) at 100 Hz
    4.24
    """
    m, ts, d = float(mass_kg), float(sample_s), int(delay_samples)
    # the state: [x, v], the integral I when there is one (with ki = 0 it would be a pole at z = 1 that
    # nothing feeds back), then the d commands still on their way
    gains = [-kp, -kd] if ki == 0.0 else [-kp - ki * ts, -kd, -ki]
    k = len(gains)
    n = k + d
    a = np.zeros((n, n))
    u = np.zeros(n)
    u[:k] = gains  # the command from the state: u = -kp x - kd v - ki (I + ts x)
    applied = u if d == 0 else np.eye(n)[n - 1]  # the force over the sample: the command d samples old
    a[0, :] = applied * ts * ts / (2 * m)
    a[0, 0] += 1.0
    a[0, 1] += ts
    a[1, :] = applied * ts / m
    a[1, 1] += 1.0
    if k == 3:
        a[2, 0] += ts
        a[2, 2] += 1.0
    if d:
        a[k, :] = u
        for j in range(k + 1, n):
            a[j, j - 1] = 1.0
    return np.linalg.eigvals(a)
