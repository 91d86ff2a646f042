"""Experiments to run on a stage, and a virtual rig that runs them.

An experiment is a reference trajectory ``t,x`` (REF.csv) for the user's own position loop. The
classic ones (:func:`experiment`):

* ``"stribeck"``: constant-velocity segments over a logarithmic speed grid, each run forwards then
  backwards, long enough at every speed to slide well past the presliding range; the friction at
  each plateau is the Stribeck curve's value there;
* ``"presliding"``: small reversals, sinusoidal, of growing amplitude (0.5 µm to 50 µm), each held
  for two cycles: the hysteresis and its non-local memory;
* ``"identification"``: a persistently exciting sum of sines, slow and large (sliding through the
  whole speed range, with reversals) plus faster small ones (acceleration for the mass, presliding
  at every reversal): the joint fit of :func:`frictionlab.identify_from_rig`.

Record on the stage, at a uniform rate, the encoder position and the force (or the current times the
force constant) that the controller commanded, ``t,x,u``. The **virtual rig** (:func:`run_rig`) does
the same on a simulated plant: a PID position loop through a chosen sensing chain, recording what a
drive records.
"""
from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from .._errors import InputError
from ..control.closed_loop import PID, Recorded, track

__all__ = ["EXPERIMENTS", "experiment", "run_rig", "describe"]

EXPERIMENTS = ("stribeck", "presliding", "identification")

_DESCRIPTIONS = {
    "stribeck": "constant-velocity segments over a logarithmic speed grid, forwards and backwards; the mean "
                "command on each plateau (after the acceleration) is the friction at that speed",
    "presliding": "sinusoidal reversals of growing amplitude (0.5-50 um, two cycles each, 1 Hz); plot the "
                  "command against the position for the presliding hysteresis",
    "identification": "a sum of sines (2 mm at 0.5 Hz, 50 um at 5 Hz, 20 um at 3 Hz): sliding through the "
                      "speed range, reversals, and acceleration for the mass; fit with frictionlab identify",
}


def describe(kind: str) -> str:
    """How to run and record an experiment."""
    _check_kind(kind)
    return (f"{kind}: {_DESCRIPTIONS[kind]}. Track REF.csv (t,x) with your position loop, and record at a uniform "
            f"rate t (s), the encoder position x (m) and the commanded force u (N) as DATA.csv with the header t,x,u.")


def _check_kind(kind):
    if kind not in EXPERIMENTS:
        raise InputError(f"invalid experiment kind = {kind!r}: expected one of {', '.join(EXPERIMENTS)}")


def _speed_segments(speeds, accel, travel, sample_s):
    """Velocity samples of: for each speed, accelerate to +v, hold until `travel` is covered, come to
    rest, then the same backwards (trapezoids with acceleration `accel`)."""
    v_out = [np.zeros(int(0.05 / sample_s))]
    for v in speeds:
        for sign in (1.0, -1.0):
            t_ramp = v / accel
            n_ramp = max(2, int(np.ceil(t_ramp / sample_s)))
            ramp = np.linspace(0.0, v, n_ramp)
            hold = max(0.0, (travel - v * t_ramp) / v)
            n_hold = max(1, int(np.ceil(hold / sample_s)))
            seg = np.concatenate([ramp, np.full(n_hold, v), ramp[::-1], np.zeros(int(0.05 / sample_s))])
            v_out.append(sign * seg)
    return np.concatenate(v_out)


def experiment(kind: str, *, sample_s: float = 1e-4, duration_s: Optional[float] = None,
               speeds_m_per_s: Tuple[float, float] = (1e-5, 1e-2), n_speeds: int = 8,
               travel_m: float = 2e-4) -> Tuple[np.ndarray, np.ndarray]:
    """The reference ``(t, x)`` of an experiment (see the module docs), sampled every ``sample_s``.

    ``duration_s`` applies to the identification experiment (default 4 s); the Stribeck one lasts as
    long as its grid needs (``n_speeds`` speeds over ``speeds_m_per_s``, ``travel_m`` at each, both
    directions); the presliding one 12 s.
    """
    _check_kind(kind)
    if not (np.isfinite(sample_s) and sample_s > 0):
        raise InputError(f"invalid sample_s = {sample_s}: must be a finite number > 0")
    if kind == "identification":
        T = 4.0 if duration_s is None else float(duration_s)
        if not (np.isfinite(T) and T > 0):
            raise InputError(f"invalid duration_s = {duration_s}: must be a finite number > 0")
        t = np.arange(0.0, T + 0.5 * sample_s, sample_s)
        # each sine faded in over 0.25 s, so the reference starts at rest
        fade = np.minimum(t / 0.25, 1.0) ** 2
        x = fade * (2e-3 * np.sin(np.pi * t) + 5e-5 * np.sin(10 * np.pi * t) + 2e-5 * np.sin(6 * np.pi * t + 1.0))
        return t, x
    if kind == "presliding":
        amps = np.geomspace(5e-7, 5e-5, 6)
        t = np.arange(0.0, 12.0 + 0.5 * sample_s, sample_s)
        a = amps[np.minimum((t // 2.0).astype(int), len(amps) - 1)]
        return t, a * np.sin(2 * np.pi * t)  # the amplitude changes at t = 2, 4, ... s, where sin = 0
    lo, hi = speeds_m_per_s
    if not (0 < lo < hi and np.isfinite(hi)):
        raise InputError(f"invalid speeds_m_per_s = {speeds_m_per_s}: expected 0 < low < high")
    if int(n_speeds) < 1:
        raise InputError(f"invalid n_speeds = {n_speeds}: must be >= 1")
    if not (np.isfinite(travel_m) and travel_m > 0):
        raise InputError(f"invalid travel_m = {travel_m}: must be a finite number > 0")
    v = _speed_segments(np.geomspace(lo, hi, int(n_speeds)), 0.05, float(travel_m), sample_s)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * sample_s)])
    return np.arange(len(x)) * sample_s, x


def run_rig(plant, t_ref, x_ref, *, controller=None, sample_s: float = 1e-4, sensing=None, actuation=None):
    """Run an experiment on a simulated plant as a rig would: a position loop (default: the paper's PID)
    tracks ``(t_ref, x_ref)``, sampled every ``sample_s`` through ``sensing`` and ``actuation``.

    Returns ``(t, x_measured, u_command, result)``: what the rig records, and the whole
    :class:`~frictionlab.TrackingResult` (true motion and friction) for checking.
    """

    t_ref, x_ref = np.asarray(t_ref, float), np.asarray(x_ref, float)
    ctrl = PID.paper_pid() if controller is None else controller
    r = track(plant, ctrl, Recorded(t_ref, x_ref), t_end_s=float(t_ref[-1]), sample_s=sample_s, sensing=sensing,
              actuation=actuation)
    return r.time, r.x_measured, r.u_command, r
