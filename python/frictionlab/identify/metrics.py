"""The error measures of every identification and comparison, in one place.

* :func:`relerr`: ``100 ‖y − ŷ‖ / ‖y‖`` [%], the EMPS benchmark's measure (Janot, Gautier & Brunot,
  *Data set and reference models of EMPS*, 2019);
* :func:`nrms`: the RMS error over the range of ``y`` (a fraction), the friction identifications';
* :func:`rms` and :func:`mae`: the RMS and the mean absolute error, in ``y``'s units (MAE is BAM's
  replay score, in rad).
"""
from __future__ import annotations

import numpy as np

__all__ = ["relerr", "nrms", "rms", "mae"]


def relerr(y, y_hat) -> float:
    """``100 ||y - y_hat|| / ||y||`` [%]."""
    y, y_hat = np.asarray(y, dtype=float), np.asarray(y_hat, dtype=float)
    return float(100.0 * np.linalg.norm(y - y_hat) / np.linalg.norm(y))


def rms(residual) -> float:
    """``sqrt(mean(r²))``."""
    r = np.asarray(residual, dtype=float)
    return float(np.sqrt(np.mean(r ** 2)))


def nrms(y, y_hat) -> float:
    """The RMS of ``y − y_hat`` over the range of ``y``."""
    y, y_hat = np.asarray(y, dtype=float), np.asarray(y_hat, dtype=float)
    return float(np.sqrt(np.mean((y - y_hat) ** 2)) / np.ptp(y))


def mae(y, y_hat) -> float:
    """``mean(|y − y_hat|)``."""
    y, y_hat = np.asarray(y, dtype=float), np.asarray(y_hat, dtype=float)
    return float(np.mean(np.abs(y - y_hat)))
