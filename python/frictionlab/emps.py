"""The EMPS benchmark: a real positioning stage's measured data and its published reference model.

Janot, Gautier & Brunot, "Data Set and Reference Models of EMPS", 2019 Workshop on Nonlinear System
Identification Benchmarks: a prismatic joint of a machine tool (DC motor, ball screw), its position
measured at 1 kHz under a PD loop. The benchmark's reference model is the inverse dynamic model
identified by least squares (IDIM-LS),

    u = M x'' + F_v x' + F_c sgn(x') + offset,

on the regressors [x'', x', sgn x', 1], by a fixed protocol that this module reproduces exactly as the
benchmark's MATLAB scripts run it (:func:`protocol`):

1. the position through a 4th-order Butterworth low-pass at 100 Hz by MATLAB's ``filtfilt``
   (:func:`matlab_filtfilt`: odd-reflection padding of 3 x (filter length - 1) samples, not scipy's
   default 3 x filter length);
2. x' by the benchmark's ``diffcent`` (:func:`diffcent`: central differences, one-sided at the two
   ends) and x'' by ``diffcent`` of x';
3. the first 49 samples dropped;
4. regressors and force decimated by 10 with MATLAB's ``decimate`` (:func:`matlab_decimate`: an
   order-8 Chebyshev type I low-pass at 0.8 of the new Nyquist rate, 0.05 dB ripple, by ``filtfilt``,
   the kept samples aligned to the record's end).

The sample period is the record's mean step ``(t[-1] - t[0]) / (n - 1)`` (1 ms here; the recording
clock's jitter of a few 1e-8 s is not the period). The asymmetric variant has five parameters and no
offset, [x'', x'+, sgn+, x'-, sgn-], the regressors split by the sign of x' before decimation.
The error measure is ``relerr = 100 ||y - y_hat|| / ||y||`` on the decimated force.

Examples
--------
>>> import frictionlab as fl
>>> fit = fl.emps.idim_ls(fl.emps.load())
>>> round(fit.parameters["M"], 2), round(fit.relerr_percent, 2)
(95.11, 4.08)
"""
from __future__ import annotations

import gzip
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Optional, Sequence

import numpy as np

from ._errors import InputError

__all__ = ["RIG", "PUBLISHED", "PUBLISHED_ASYMMETRIC", "EmpsData", "Protocol", "IdimFit", "load", "protocol",
           "idim_ls", "diffcent", "matlab_filtfilt", "matlab_decimate", "relerr"]

DATA_FILE = Path(__file__).parent / "data" / "emps_estimation.csv.gz"

#: The rig's constants (the benchmark's data file): drive gain [N/V], outer position-loop gain [1/s],
#: inner velocity-loop gain [V/(m/s)], the drive's saturation [V].
RIG = {"g_tau_n_per_v": 35.15065188, "k_p_per_s": 160.18, "k_v_v_s_per_m": 243.45, "saturation_v": 10.0}

#: The published IDIM-LS model and its relative error on the estimation set [%].
PUBLISHED = {"M": 95.1089, "F_v": 203.5034, "F_c": 20.3935, "offset": -3.1648, "relerr": 4.0834}
#: The published asymmetric variant.
PUBLISHED_ASYMMETRIC = {"M": 95.1540, "F_v+": 166.7061, "F_c+": 20.1440, "F_v-": 240.4236,
                        "F_c-": 20.6277, "relerr": 3.1117}

#: Sampling tolerance: a step may differ from the mean step by this fraction of it (a real clock's
#: jitter: 4e-5 of the step in the EMPS record) before the record counts as not uniformly sampled.
STEP_TOLERANCE = 1e-3


@dataclass(frozen=True)
class EmpsData:
    """A record of the stage: time [s], measured position [m], force [N], and the reference [m] if known."""

    t: np.ndarray
    x: np.ndarray
    u: Optional[np.ndarray] = None
    x_ref: Optional[np.ndarray] = None

    def __post_init__(self):
        n = len(self.t)
        for name in ("t", "x", "u", "x_ref"):
            if getattr(self, name) is None:
                continue
            object.__setattr__(self, name, np.ascontiguousarray(getattr(self, name), dtype=float))
            a = getattr(self, name)
            if len(a) != n:
                raise InputError(f"invalid {name}: it has {len(a)} samples but t has {n}")
            bad = np.flatnonzero(~np.isfinite(a))
            if bad.size:
                raise InputError(f"invalid {name}[{bad[0]}] = {a[bad[0]]}: it must be finite")

    @property
    def sample_period_s(self) -> float:
        """The mean step (the clock's jitter averaged out), after checking that the steps are uniform
        within :data:`STEP_TOLERANCE`."""
        return sample_period(self.t)


def sample_period(t: np.ndarray) -> float:
    """The mean sample period of ``t``; a ``t`` that does not increase, or whose steps vary by more than
    :data:`STEP_TOLERANCE` of the mean, is a named error."""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        raise InputError(f"invalid t: it has {t.size} sample(s); at least 2 are needed")
    steps = np.diff(t)
    if not np.all(steps > 0):
        k = int(np.flatnonzero(~(steps > 0))[0])
        raise InputError(f"invalid t: it must increase, but t[{k + 1}] = {t[k + 1]} follows t[{k}] = {t[k]}")
    mean = (t[-1] - t[0]) / (t.size - 1)
    worst = int(np.argmax(np.abs(steps - mean)))
    if abs(steps[worst] - mean) > STEP_TOLERANCE * mean:
        raise InputError(f"invalid t: not uniformly sampled (t[{worst + 1}] - t[{worst}] = {steps[worst]:.9g} s, "
                         f"the mean step is {mean:.9g} s; a tolerance of {STEP_TOLERANCE:g} of the step)")
    return float(mean)


def load(path=None, *, force_gain_n_per_v: Optional[float] = None, require_u: bool = True) -> EmpsData:
    """The benchmark's estimation set (shipped with frictionlab), or a stage's record with the columns
    ``t,x,u`` (s, m, N) and optionally ``x_ref`` (m), CSV, optionally gzip-compressed. Other columns are
    accepted and ignored. ``force_gain_n_per_v``: ``u`` is in volts, the force is ``gain * u``.
    ``require_u=False``: a record of the motion alone (``t,x``) is accepted too (for a prediction)."""
    path = DATA_FILE if path is None else Path(path)
    if force_gain_n_per_v is not None and not (math.isfinite(force_gain_n_per_v) and force_gain_n_per_v > 0):
        raise InputError(f"invalid --force-gain / force_gain_n_per_v = {force_gain_n_per_v!r} N/V: it must be a finite "
                         f"number > 0")
    opener = gzip.open if str(path).endswith(".gz") else open
    try:
        with opener(path, "rt") as f:
            header = [h.strip() for h in f.readline().strip().split(",")]
            data = np.loadtxt(f, delimiter=",", ndmin=2)
    except (OSError, ValueError, EOFError) as e:
        raise InputError(f"invalid data file {str(path)!r}: {e}") from None
    missing = [c for c in (("t", "x", "u") if require_u else ("t", "x")) if c not in header]
    if missing:
        raise InputError(f"invalid data file {str(path)!r}: no column {missing[0]!r} (header: {','.join(header)})")
    if data.shape[0] == 0 or data.shape[1] != len(header):
        raise InputError(f"invalid data file {str(path)!r}: {data.shape[0]} rows of {data.shape[1]} columns under a "
                         f"header of {len(header)}")
    col = {name: data[:, i] for i, name in enumerate(header)}
    u = col.get("u")
    if u is not None and force_gain_n_per_v is not None:
        u = force_gain_n_per_v * u
    return EmpsData(t=col["t"], x=col["x"], u=u, x_ref=col.get("x_ref"))


def matlab_filtfilt(b, a, y) -> np.ndarray:
    """Zero-phase filtering as MATLAB's ``filtfilt`` does it: odd reflection at both ends over
    ``3 (max(len(a), len(b)) - 1)`` samples, the filter's state started at its steady state."""
    pad = 3 * (max(len(a), len(b)) - 1)
    if len(y) <= pad:
        raise InputError(f"invalid data: {len(y)} samples; the filter needs more than {pad}")
    from scipy import signal  # here, not at the top: scipy.signal is 0.6 s of every `import frictionlab`

    return signal.filtfilt(b, a, y, padtype="odd", padlen=pad)


def diffcent(y, period_s: float) -> np.ndarray:
    """The benchmark's derivative: ``[(y2 - y1), (y(3:n) - y(1:n-2))/2, (yn - y(n-1))] / T``."""
    y = np.asarray(y, dtype=float)
    return np.concatenate([[y[1] - y[0]], 0.5 * (y[2:] - y[:-2]), [y[-1] - y[-2]]]) / period_s


def matlab_decimate(y, factor: int) -> np.ndarray:
    """MATLAB's ``decimate(y, r)``: an order-8 Chebyshev type I low-pass at 0.8/r (0.05 dB ripple) by
    :func:`matlab_filtfilt`, then every r-th sample, the last one kept."""
    from scipy import signal  # (as in matlab_filtfilt)

    b, a = signal.cheby1(8, 0.05, 0.8 / factor)
    filtered = matlab_filtfilt(b, a, y)
    return filtered[_first_kept(len(y), factor)::factor]


def _first_kept(n: int, factor: int) -> int:
    """The 0-based index of the first sample MATLAB's ``decimate`` keeps of n (its ``nbeg``, so that the
    last sample is kept)."""
    return factor - (factor * math.ceil(n / factor) - n) - 1


def relerr(y, y_hat) -> float:
    """``100 ||y - y_hat|| / ||y||`` [%]."""
    y, y_hat = np.asarray(y, dtype=float), np.asarray(y_hat, dtype=float)
    return float(100.0 * np.linalg.norm(y - y_hat) / np.linalg.norm(y))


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

    def decimated(self, column) -> np.ndarray:
        """A full-rate column of this protocol, decimated as the benchmark decimates."""
        return matlab_decimate(column, self.decimation)

    def decimated_times(self) -> np.ndarray:
        """The times of the samples :meth:`decimated` keeps."""
        return self.t[_first_kept(len(self.t), self.decimation)::self.decimation]

    def train_rows(self, train_fraction: float) -> np.ndarray:
        """The decimated samples with ``t < t₀ + train_fraction (t_end − t₀)``: a training block."""
        return self.decimated_times() < self.t[0] + train_fraction * (self.t[-1] - self.t[0])


def protocol(data: EmpsData, *, cutoff_hz: float = 100.0, drop: int = 49, decimation: int = 10) -> Protocol:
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
                    decimation=decimation)


@dataclass(frozen=True)
class IdimFit:
    """An IDIM-LS fit: parameters, their standard deviations (from the residual and the decimated
    regressors, the benchmark's ``sqrt(diag(sigma^2 (W'W)^-1))``) and the relative error [%]."""

    parameters: Dict[str, float]
    std: Dict[str, float]
    relerr_percent: float
    regressors: tuple = field(repr=False)
    y: np.ndarray = field(repr=False)
    y_hat: np.ndarray = field(repr=False)

    def relative_std_percent(self) -> Dict[str, float]:
        return {k: 100.0 * self.std[k] / abs(self.parameters[k]) for k in self.parameters}


def _columns(p: Protocol, asymmetric: bool):
    sgn = np.sign(p.v)
    if asymmetric:
        pos, neg = p.v > 0, p.v < 0
        return (("M", "F_v+", "F_c+", "F_v-", "F_c-"),
                (p.a, np.where(pos, p.v, 0.0), pos * 1.0, np.where(neg, p.v, 0.0), -1.0 * neg))
    return ("M", "F_v", "F_c", "offset"), (p.a, p.v, sgn, np.ones_like(p.v))


def idim_ls(data: EmpsData, *, asymmetric: bool = False, train: Optional[Sequence[bool]] = None,
            **protocol_options) -> IdimFit:
    """The benchmark's IDIM-LS fit of ``data`` (symmetric: M, F_v, F_c, offset; ``asymmetric``: M,
    F_v+, F_c+, F_v-, F_c-), by :func:`protocol`. ``train`` (a boolean mask over the decimated samples)
    fits on part of the record; the relative error is then the training part's."""
    if data.u is None:
        raise InputError("invalid data: no force u to fit")
    p = protocol(data, **protocol_options)
    names, cols = _columns(p, asymmetric)
    w = np.column_stack([p.decimated(c) for c in cols])
    y = p.decimated(p.u)
    rows = slice(None) if train is None else np.asarray(train, dtype=bool)
    rank = np.linalg.matrix_rank(w[rows])
    if rank < len(names):
        quiet = [n for n, c in zip(names, w[rows].T) if not np.any(c)]
        raise InputError(f"invalid data: the record does not excite every parameter ({len(names)} regressors, "
                         f"rank {rank}{'; zero: ' + ', '.join(quiet) if quiet else ''})")
    theta, *_ = np.linalg.lstsq(w[rows], y[rows], rcond=None)
    resid = y[rows] - w[rows] @ theta
    dof = max(len(resid) - len(theta), 1)
    cov = float(resid @ resid) / dof * np.linalg.inv(w[rows].T @ w[rows])
    return IdimFit(parameters=dict(zip(names, map(float, theta))),
                   std=dict(zip(names, map(float, np.sqrt(np.diag(cov))))),
                   relerr_percent=relerr(y[rows], w[rows] @ theta), regressors=(names, w), y=y, y_hat=w @ theta)
