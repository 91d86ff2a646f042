"""A record, and the one check every identification makes of its data.

A :class:`Record` is what a rig or a stage writes: sample times, the measured position, the applied
force (or a measured friction), optionally the reference, plus free-form metadata. Every
identification takes one (or its columns) and checks them with :func:`check_columns`: equal lengths,
enough samples, finite values, increasing times, motion; and, for the methods that differentiate or
filter on a grid, uniform sampling within :data:`SAMPLING_TOLERANCE` of the mean step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Optional

import numpy as np

from .._errors import InputError

__all__ = ["Record", "AXES", "SAMPLING_TOLERANCE", "check_columns", "sample_period", "is_uniform", "resample"]

#: The kinds of axis a record (and a parameter file) can be of.
AXES = ("linear", "rotary")

#: Sampling tolerance: a step may differ from the mean step by this fraction of it (a real clock's
#: jitter: 4e-5 of the step in the EMPS record) before the record counts as not uniformly sampled.
SAMPLING_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Record:
    """A record: time ``t`` [s], measured position ``x`` [m], the force ``u`` [N] if recorded, the
    reference ``x_ref`` [m] if known, and ``meta`` (where it came from, units, anything the user keeps
    with it). Columns are float arrays of one length, every value finite (checked here)."""

    t: np.ndarray
    x: np.ndarray
    u: Optional[np.ndarray] = None
    x_ref: Optional[np.ndarray] = None
    meta: Dict[str, object] = field(default_factory=dict, compare=False)
    #: "linear" (m, N, kg) or "rotary" (rad, N·m or the drive's current, kg·m²): the same equations
    axis: str = "linear"

    def __post_init__(self):
        if self.axis not in AXES:
            raise InputError(f"invalid axis = {self.axis!r}: expected one of {', '.join(AXES)}")
        n = len(self.t)
        for name in ("t", "x", "u", "x_ref"):
            if getattr(self, name) is None:
                continue
            object.__setattr__(self, name, np.ascontiguousarray(getattr(self, name), dtype=float))
            a = getattr(self, name)
            if len(a) != n:
                raise InputError(f"invalid {name}: it has {len(a)} samples but t has {n}")
            _finite(name, a, None)

    @property
    def sample_period_s(self) -> float:
        """The mean step (the clock's jitter averaged out), after checking that the steps are uniform
        within :data:`SAMPLING_TOLERANCE`."""
        return sample_period(self.t)


def _finite(name, a, where):
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        at = f" in {where}" if where else ""
        raise InputError(f"invalid {name}[{bad[0]}] = {a[bad[0]]}{at}: it must be a finite number")


def _increasing(t, where):
    steps = np.diff(t)
    if not np.all(steps > 0):
        k = int(np.flatnonzero(~(steps > 0))[0])
        at = f"invalid {where}: " if where else "invalid t: "
        raise InputError(f"{at}t must increase, but t[{k + 1}] = {t[k + 1]} follows t[{k}] = {t[k]}")


def sample_period(t, where: Optional[str] = None) -> float:
    """The mean sample period of ``t``; a ``t`` that does not increase, or whose steps vary by more than
    :data:`SAMPLING_TOLERANCE` of the mean, is a named error."""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        raise InputError(f"invalid t: it has {t.size} sample(s); at least 2 are needed")
    _increasing(t, where)
    steps = np.diff(t)
    mean = (t[-1] - t[0]) / (t.size - 1)
    worst = int(np.argmax(np.abs(steps - mean)))
    if abs(steps[worst] - mean) > SAMPLING_TOLERANCE * mean:
        at = f"invalid {where}" if where else "invalid t"
        raise InputError(f"{at}: not uniformly sampled (t[{worst + 1}] - t[{worst}] = {steps[worst]:.9g} s, "
                         f"the mean step is {mean:.9g} s; a tolerance of {SAMPLING_TOLERANCE:g} of the step)")
    return float(mean)


def check_columns(where: str, *, min_samples: int, uniform: bool = False, still: tuple = (),
                  **columns) -> None:
    """Check a record's columns (``t`` first, then the others by name): 1-D and equally long, at least
    ``min_samples``, finite, ``t`` increasing and, with ``uniform``, uniformly sampled
    (:func:`sample_period`); no column except those named in ``still`` constant."""
    arrays = {k: np.asarray(v) for k, v in columns.items()}
    names = list(arrays)
    n = len(arrays["t"])
    if not all(a.ndim == 1 and len(a) == n for a in arrays.values()):
        raise InputError(f"invalid {where}: {', '.join(names[:-1])} and {names[-1]} must be 1-D and equally long "
                         f"({', '.join(str(a.shape) for a in arrays.values())})")
    if n < min_samples:
        raise InputError(f"invalid {where}: {n} samples; at least {min_samples} are needed")
    for k, a in arrays.items():
        _finite(k, a, where)
    if uniform:
        sample_period(arrays["t"], where)
    else:
        _increasing(arrays["t"], where)
    for k, a in arrays.items():
        if k != "t" and k not in still and np.ptp(a) <= 0:
            what = "the position never changes: nothing moves" if k == "x" else "nothing to identify"
            raise InputError(f"invalid {where}: column {k} is constant ({a[0]:g}); {what}")


def is_uniform(t) -> bool:
    """Whether ``t`` increases with steps within :data:`SAMPLING_TOLERANCE` of its mean step."""
    try:
        sample_period(t)
    except InputError:
        return False
    return True


def resample(record: Record, step_s: Optional[float] = None):
    """``record`` on a uniform clock: every column linearly interpolated at ``t₀ + k h`` (``h`` the
    record's mean step unless given), and the error that costs, stated: the largest difference between
    the linear and a cubic-spline interpolation of x and of u at the new times (an estimate of the
    interpolation's own error, which is of the order of the difference between the two). Returns
    ``(record, {"step_s", "samples", "x_error", "u_error"})``. For a record whose clock is a host
    polling a drive (steps that vary by several percent); a record that does not increase is an error."""
    from scipy.interpolate import CubicSpline

    t = np.asarray(record.t, dtype=float)
    if t.size < 4:
        raise InputError(f"invalid t: {t.size} samples; at least 4 are needed to resample")
    _increasing(t, None)
    h = float((t[-1] - t[0]) / (t.size - 1)) if step_s is None else float(step_s)
    if not (math.isfinite(h) and h > 0):
        raise InputError(f"invalid step_s = {step_s!r}: it must be a finite number > 0")
    tn = t[0] + h * np.arange(int(math.floor((t[-1] - t[0]) / h + 1e-9)) + 1)
    cols, err = {}, {}
    for name in ("x", "u", "x_ref"):
        v = getattr(record, name)
        if v is None:
            cols[name] = None
            continue
        lin = np.interp(tn, t, v)
        cols[name] = lin
        if name != "x_ref":
            err[f"{name}_error"] = float(np.max(np.abs(lin - CubicSpline(t, v)(tn))))
    out = Record(t=tn, x=cols["x"], u=cols["u"], x_ref=cols["x_ref"], meta=dict(record.meta), axis=record.axis)
    return out, {"step_s": h, "samples": int(tn.size), **err}
