"""Least-squares fits of Stribeck curves (the paper's section V.A, Fig. 3)."""
from __future__ import annotations

from typing import Tuple

import numpy as np

from . import _core
from ._errors import InputError

__all__ = ["fit_polynomial", "PAPER_FIT_INTERVAL_M_PER_S", "PAPER_FIT_SAMPLES"]

#: Ω that reproduces Table I's LS/True column within 0.16% (found by search; docs/paper-notes.md): the
#: adaptive compensator's default Ω, read from the core's design.
PAPER_FIT_INTERVAL_M_PER_S: Tuple[float, float] = tuple(dict(_core.adaptive_design_defaults())["speed_interval_m_per_s"])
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
