"""Least-squares fits of Stribeck curves: the polynomial curve (12) to a model curve on Ω (the paper's
section V.A, Fig. 3, the adaptive compensator's initial β), and both curves from steady-state (speed,
friction) pairs: the polynomial by linear least squares, the exponential curve (5) by bounded
nonlinear least squares (scipy)."""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from .._core import adaptive_design_defaults
from .._errors import InputError
from ..models.friction import ExponentialStribeck

__all__ = ["fit_polynomial", "fit_polynomial_stribeck", "fit_exponential_stribeck", "PAPER_FIT_INTERVAL_M_PER_S",
           "PAPER_FIT_SAMPLES"]

#: Ω that reproduces Table I's LS/True column within 0.16% (found by search; docs/paper-notes.md): the
#: adaptive compensator's default Ω, read from the core's design.
PAPER_FIT_INTERVAL_M_PER_S: Tuple[float, float] = tuple(dict(adaptive_design_defaults())["speed_interval_m_per_s"])
#: Uniform samples of Ω used for the fit.
PAPER_FIT_SAMPLES: int = 1001


def fit_polynomial(curve, order: int, interval_m_per_s=PAPER_FIT_INTERVAL_M_PER_S,
                   samples: int = PAPER_FIT_SAMPLES) -> Tuple[np.ndarray, float, float]:
    """Fit ``s*(v) = sum_j beta_j |v|^(j-1)`` of the given order to ``curve`` on Ω by linear least squares.

    Parameters
    ----------
    curve : callable
        The curve to fit, ``curve(speed_array) -> s`` (e.g. an :class:`ExponentialStribeck`).
    order : int
        n >= 1.
    interval_m_per_s : (float, float)
        Ω = [lo, hi], 0 <= lo < hi.
    samples : int
        Uniform samples of Ω (>= order).

    Returns
    -------
    beta : ndarray, shape (order,)
    max_abs_error, rms_error : float
        Of the fit over the samples [N].

    Examples
    --------
    >>> import frictionlab as fl
    >>> beta, emax, erms = fit_polynomial(fl.ExponentialStribeck.paper(), 4)
    >>> [round(float(b / t), 2) for b, t in zip(beta, [0.92, -516.1794, 1.37e5, -1.24e7])]
    [1.0, 1.0, 1.0, 1.0]
    """
    order = int(order)
    lo, hi = (float(v) for v in interval_m_per_s)
    if order < 1:
        raise InputError(f"invalid order = {order}: must be >= 1")
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 <= lo < hi):
        raise InputError(f"invalid interval_m_per_s = ({lo}, {hi}): need 0 <= lo < hi")
    if samples < order:
        raise InputError(f"invalid samples = {samples}: need at least order = {order}")
    v = np.linspace(lo, hi, int(samples))
    return least_squares_polynomial(v, np.asarray(curve(v), dtype=float), order, hi)


def least_squares_polynomial(v: np.ndarray, s: np.ndarray, order: int, speed_scale: float) -> Tuple[np.ndarray, float, float]:
    """``β`` of ``Σ_j β_j v^(j-1)`` fitted to ``s`` at the speeds ``v`` by linear least squares, with its max and
    RMS residual. The Vandermonde matrix is scaled by ``speed_scale`` (the top of Ω) for conditioning and the
    coefficients rescaled after the solve."""
    A = np.vander(v / speed_scale, order, increasing=True)
    coef, *_ = np.linalg.lstsq(A, s, rcond=None)
    r = A @ coef - s
    return coef / speed_scale ** np.arange(order), float(np.abs(r).max()), float(np.sqrt(np.mean(r ** 2)))


def _check_xy(name_x, v, name_y, f, minimum=4):
    v = np.asarray(v, float)
    f = np.asarray(f, float)
    if v.ndim != 1 or v.shape != f.shape:
        raise InputError(f"invalid data: {name_x} and {name_y} must be 1-D and equally long ({v.shape} vs {f.shape})")
    if len(v) < minimum:
        raise InputError(f"invalid data: {len(v)} samples; at least {minimum} are needed")
    for n, a in ((name_x, v), (name_y, f)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise InputError(f"invalid {n}[{bad[0]}] = {a[bad[0]]}: not a finite number")
    return v, f


def fit_polynomial_stribeck(speed_m_per_s, friction_n, order: int, interval_m_per_s=None):
    """Polynomial Stribeck curve of any order from steady-state data, by linear least squares on Ω.

    Returns (beta, max_abs_error, rms_error) over the samples inside Ω (default: all samples).
    """
    v, f = _check_xy("speed", np.abs(speed_m_per_s), "friction", np.abs(friction_n), minimum=int(order))
    lo, hi = interval_m_per_s if interval_m_per_s is not None else (float(v.min()), float(v.max()))
    m = (v >= lo) & (v <= hi)
    if m.sum() < order:
        raise InputError(f"invalid interval_m_per_s = ({lo}, {hi}): only {int(m.sum())} samples inside, need {order}")
    return least_squares_polynomial(v[m], f[m], int(order), hi)


def fit_exponential_stribeck(speed_m_per_s, friction_n) -> Tuple[ExponentialStribeck, float, float]:
    """Eq. (5) from steady-state data by bounded nonlinear least squares (scipy.optimize.least_squares).

    Returns (curve, max_abs_error, rms_error).

    Examples
    --------
    >>> import numpy as np, frictionlab as fl
    >>> s = fl.ExponentialStribeck.paper(); v = np.linspace(1e-5, 6e-3, 200)
    >>> c, emax, erms = fit_exponential_stribeck(v, s(v))
    >>> round(c.static_n, 3), round(c.shape, 2), erms < 1e-9
    (1.05, 0.78, True)
    """
    from scipy.optimize import least_squares

    v, f = _check_xy("speed", np.abs(speed_m_per_s), "friction", np.abs(friction_n))
    fc0, fs0 = float(np.percentile(f, 5)), float(f.max())
    vs0 = float(np.median(v)) or 1e-3

    def curve(p):
        fc, dfs, lvs, lsig = p
        return fc + dfs * np.exp(-(v / math.exp(lvs)) ** math.exp(lsig))

    p0 = [max(fc0, 1e-6), max(fs0 - fc0, 1e-6), math.log(vs0), 0.0]
    sol = least_squares(lambda p: curve(p) - f, p0, bounds=([1e-12, 0.0, -30, -3], [np.inf, np.inf, 10, 3]))
    fc, dfs, lvs, lsig = sol.x
    c = ExponentialStribeck(coulomb_n=fc, static_n=fc + dfs, stribeck_velocity_m_per_s=math.exp(lvs), shape=math.exp(lsig))
    r = curve(sol.x) - f
    return c, float(np.abs(r).max()), float(np.sqrt(np.mean(r ** 2)))
