"""The signal protocol of inverse-dynamics identification: a record's position filtered zero-phase, its
velocity and acceleration by central differences, the first samples dropped, every column decimated.

It is the EMPS benchmark's protocol (Janot, Gautier & Brunot, *Data Set and Reference Models of
EMPS*, 2019), reproduced exactly as the benchmark's MATLAB scripts run it, and it serves any stage:

1. the position through a 4th-order Butterworth low-pass (100 Hz by default) by MATLAB's ``filtfilt``
   (:func:`matlab_filtfilt`: odd-reflection padding of 3 x (filter length - 1) samples, not scipy's
   default 3 x filter length);
2. x' by the benchmark's ``diffcent`` (:func:`diffcent`: central differences, one-sided at the two
   ends) and x'' by ``diffcent`` of x';
3. the first ``drop`` samples dropped (49 by default);
4. regressors and force decimated (by 10 by default) with MATLAB's ``decimate``
   (:func:`matlab_decimate`: an order-8 Chebyshev type I low-pass at 0.8 of the new Nyquist rate,
   0.05 dB ripple, by ``filtfilt``, the kept samples aligned to the record's end).

The sample period is the record's mean step ``(t[-1] - t[0]) / (n - 1)`` (a recording clock's jitter is
not the period; :data:`frictionlab.identify.record.SAMPLING_TOLERANCE`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .._errors import InputError
from .record import Record

__all__ = ["Protocol", "protocol", "matlab_filtfilt", "matlab_decimate", "diffcent", "first_kept"]


def matlab_filtfilt(b, a, y) -> np.ndarray:
    """Zero-phase filtering as MATLAB's ``filtfilt`` does it: odd reflection at both ends over
    ``3 (max(len(a), len(b)) - 1)`` samples, the filter's state started at its steady state."""
    pad = 3 * (max(len(a), len(b)) - 1)
    if len(y) <= pad:
        raise InputError(f"invalid data: {len(y)} samples; the filter needs more than {pad}")
    from scipy import signal  # here, not at the top: scipy.signal is 0.6 s of every `import frictionlab`

    return signal.filtfilt(b, a, y, padtype="odd", padlen=pad, axis=0)


def diffcent(y, period_s: float) -> np.ndarray:
    """The benchmark's derivative: ``[(y2 - y1), (y(3:n) - y(1:n-2))/2, (yn - y(n-1))] / T``."""
    y = np.asarray(y, dtype=float)
    return np.concatenate([[y[1] - y[0]], 0.5 * (y[2:] - y[:-2]), [y[-1] - y[-2]]]) / period_s


def matlab_decimate(y, factor: int) -> np.ndarray:
    """MATLAB's ``decimate(y, r)``: an order-8 Chebyshev type I low-pass at 0.8/r (0.05 dB ripple) by
    :func:`matlab_filtfilt`, then every r-th sample, the last one kept (a 2-D ``y``: each column)."""
    from scipy import signal  # (as in matlab_filtfilt)

    b, a = signal.cheby1(8, 0.05, 0.8 / factor)
    filtered = matlab_filtfilt(b, a, y)
    return filtered[first_kept(len(y), factor)::factor]


def first_kept(n: int, factor: int) -> int:
    """The 0-based index of the first sample MATLAB's ``decimate`` keeps of n (its ``nbeg``, so that the
    last sample is kept)."""
    return factor - (factor * math.ceil(n / factor) - n) - 1


@dataclass(frozen=True)
class Protocol:
    """The protocol's signals at full rate, the first ``drop`` samples already dropped: the filtered
    position, its velocity and acceleration, and the measured force, at the times ``t``."""

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    u: Optional[np.ndarray]
    period_s: float
    decimation: int
    #: the Butterworth's cutoff the position was filtered at [Hz]
    cutoff_hz: float = 100.0

    def decimated(self, column) -> np.ndarray:
        """A full-rate column of this protocol (or the columns of a 2-D array, each alike), decimated as
        the benchmark decimates."""
        return matlab_decimate(column, self.decimation)

    def filtered(self, column) -> np.ndarray:
        """A full-rate column through the position's Butterworth (zero-phase, as the position was): a
        term whose force shows in the acceleration, as a position map's does, must be seen through the
        filter the acceleration was (:func:`frictionlab.identify.regressors.linear_columns`)."""
        from scipy import signal

        b, a = signal.butter(4, self.cutoff_hz / (0.5 / self.period_s))
        return matlab_filtfilt(b, a, column)

    def decimated_times(self) -> np.ndarray:
        """The times of the samples :meth:`decimated` keeps."""
        return self.t[first_kept(len(self.t), self.decimation)::self.decimation]

    def train_rows(self, train_fraction: float) -> np.ndarray:
        """The decimated samples with ``t < t₀ + train_fraction (t_end − t₀)``: a training block."""
        return self.decimated_times() < self.t[0] + train_fraction * (self.t[-1] - self.t[0])


def protocol(data: Record, *, cutoff_hz: float = 100.0, drop: int = 49, decimation: int = 10) -> Protocol:
    """Filter, differentiate and trim ``data`` as the benchmark does (the module's docs)."""
    period = data.sample_period_s
    nyquist = 0.5 / period
    if not (0 < cutoff_hz < nyquist):
        raise InputError(f"invalid cutoff_hz = {cutoff_hz}: it must be > 0 and below the Nyquist rate {nyquist:g} Hz")
    if not (isinstance(decimation, int) and decimation >= 1):
        raise InputError(f"invalid decimation = {decimation!r}: it must be a whole number >= 1")
    if not (isinstance(drop, int) and drop >= 0):
        raise InputError(f"invalid drop = {drop!r}: it must be a whole number >= 0")
    if np.ptp(data.x) == 0:
        raise InputError("invalid x: the position never changes (a file without motion)")
    from scipy import signal  # (as in matlab_filtfilt)

    b, a = signal.butter(4, cutoff_hz / nyquist)
    x = matlab_filtfilt(b, a, data.x)
    v = diffcent(x, period)
    acc = diffcent(v, period)
    if len(x) - drop <= 3 * 8 * decimation:
        raise InputError(f"invalid data: {len(x)} samples leave too few after dropping {drop} for decimation "
                         f"by {decimation}")
    keep = slice(drop, None)
    return Protocol(t=data.t[keep], x=x[keep], v=v[keep], a=acc[keep], u=None if data.u is None else data.u[keep], period_s=period,
                    cutoff_hz=float(cutoff_hz),
                    decimation=decimation)
