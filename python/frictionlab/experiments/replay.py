"""A stage's closed loop replayed on an identified plant: the EMPS benchmark's simulation test.

The benchmark (Janot, Gautier & Brunot 2019) judges an identified model by simulating it in the loop
the stage ran: a PD with the derivative on the measurement, ``ν_k = k_p k_v (x_ref,k − x_m,k) − k_v v_m,k``
[V], the velocity the difference of two-sample means ``v_m,k = (x̄_k − x̄_{k−1})/T``,
``x̄_k = (x_m,k + x_m,k−1)/2``, ``|ν| ≤ 10 V``, the force ``u = g_τ ν`` held over the sample (in this
project's terms: :class:`frictionlab.PID` with ``kp = g_τ k_p k_v``, ``kd = g_τ k_v``,
``derivative="measurement"``, :class:`frictionlab.Sensing` ``velocity="averaged"`` and
:class:`frictionlab.Actuation` ``u_max_n = 10 g_τ``), following the record's own reference
``x_ref``. No quantisation; the plant starts at the protocol's filtered position and velocity of the
first sample, the loop's velocity history at its first measurement. The plant is integrated by the
project's event-locating integrator in steps of ``dt_s`` (default 0.1 ms) inside each 1 ms sample.

The scores, as the benchmark states them, are relative errors ``100 ‖y − ŷ‖/‖y‖`` over the samples
from the 50th on: the simulated position against the protocol's filtered measured position, the
simulated velocity and acceleration (``diffcent`` of the simulated position, once and twice) against
the protocol's, and the simulated force against the recorded one.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np

from .._errors import InputError
from ..control.closed_loop import track
from ..control.controllers import PID
from ..control.loop import Actuation, Sensing
from ..control.references import Recorded
from ..emps import RIG, EmpsData, diffcent, protocol, relerr
from ..models.friction import Plant
from ..simulate.open_loop import InitialState

__all__ = ["Replay", "replay", "rig_controller"]


def rig_controller(rig: Optional[Dict[str, float]] = None):
    """The benchmark's loop as frictionlab's parts: ``(PID, Sensing, Actuation)`` for the rig's
    constants (:data:`frictionlab.emps.RIG` by default)."""

    r = dict(RIG if rig is None else rig)
    g, kp, kv = r["g_tau_n_per_v"], r["k_p_per_s"], r["k_v_v_s_per_m"]
    pid = PID(kp=g * kp * kv, ki=0.0, kd=g * kv, derivative="measurement")
    return pid, Sensing(velocity="averaged"), Actuation(u_max_n=g * r["saturation_v"])


@dataclass(frozen=True)
class Replay:
    """:func:`replay`'s result: the simulated signals at every sample (``t`` from 0, the record's own
    grid ``k T``), and ``errors`` [%] (``position``, ``velocity``, ``acceleration``, ``force``) over the
    samples from ``drop`` on."""

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    u: np.ndarray
    errors: Dict[str, float]
    drop: int

    def columns(self) -> Dict[str, np.ndarray]:
        """The CSV columns ``t,x_sim,v_sim,a_sim,u_sim``."""
        return {"t": self.t, "x_sim": self.x, "v_sim": self.v, "a_sim": self.a, "u_sim": self.u}


def replay(plant: Plant, data: EmpsData, *, rig: Optional[Dict[str, float]] = None, dt_s: float = 1e-4,
           drop: int = 49, **protocol_options) -> Replay:
    """Simulate ``plant`` in the benchmark's loop following ``data.x_ref`` and score it against
    ``data`` (the module docs)."""

    if not isinstance(plant, Plant):
        raise TypeError(f"invalid plant = {plant!r:.60}: expected a frictionlab.Plant")
    if data.x_ref is None:
        raise InputError("invalid data: no x_ref column; the replay follows the record's own reference")
    if data.u is None:
        raise InputError("invalid data: no u column; the replay's force is scored against it")
    full = protocol(data, drop=0, **protocol_options)
    if not (isinstance(drop, int) and 0 <= drop < len(full.t) - 8):
        raise InputError(f"invalid drop = {drop!r}: a whole number >= 0, fewer than the record's samples")
    period = full.period_s
    n = len(data.t)
    t = np.arange(n) * period
    pid, sensing, actuation = rig_controller(rig)
    r = track(plant, pid, Recorded(t, data.x_ref), t_end_s=float(t[-1]), sample_s=period, dt_s=float(dt_s),
              sensing=sensing, actuation=actuation,
              initial=InitialState(x_m=float(full.x[0]), v_m_per_s=float(full.v[0])))
    if len(r.x) != n:
        raise RuntimeError(f"internal error: the replay recorded {len(r.x)} samples for {n}")
    x = np.asarray(r.x)
    v = diffcent(x, period)
    a = diffcent(v, period)
    u = np.asarray(r.u)
    k = slice(drop, None)
    errors = {"position": relerr(full.x[k], x[k]), "velocity": relerr(full.v[k], v[k]),
              "acceleration": relerr(full.a[k], a[k]), "force": relerr(data.u[k], u[k])}
    return Replay(t=t, x=x, v=v, a=a, u=u, errors=errors, drop=drop)
