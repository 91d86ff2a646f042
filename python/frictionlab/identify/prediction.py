"""The force an identified plant predicts for a record's motion, and its 95% prediction band."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np

from .._core import simulate_motion
from .._errors import InputError
from ..models.friction import Plant
from .metrics import relerr
from .protocol import protocol
from .record import Record
from .regressors import after_lead, columns_by_name, drive, filtered_map

__all__ = ["Prediction", "predict_force"]


@dataclass(frozen=True)
class Prediction:
    """:func:`predict_force`: at the protocol's rows (the record's from ``first_row`` on: the protocol
    drops the first samples), the predicted force ``u_pred = m ẍ + F`` and the friction ``F`` [N], and
    with a band the 95% prediction band ``u_lo, u_hi`` of the measured force; ``relerr_percent``
    against the record's force on the decimated samples (None without one)."""

    t: np.ndarray
    u_pred: np.ndarray
    friction_n: np.ndarray
    relerr_percent: Optional[float]
    first_row: int = 0
    u_lo: Optional[np.ndarray] = None
    u_hi: Optional[np.ndarray] = None


def predict_force(plant: Plant, data: Record, *, band: Optional[Dict[str, object]] = None,
                  **protocol_options) -> Prediction:
    """The force ``plant`` predicts for ``data``'s motion: its friction driven by the protocol's filtered
    position (:func:`drive_position`; a position map seen through the position's filter, as the fit sees
    it: :func:`.regressors.map_columns`) plus ``m ẍ`` (ẍ by the protocol, :func:`frictionlab.identify.protocol.protocol`).
    ``band`` (a fit's ``prediction_band``, :attr:`InverseFit.band`): also the 95% band of the measured
    force, ``u_pred ± 1.96 √(wᵀ Σ w + s²)`` with w the sample's linear regressors, Σ their covariance and
    s the fit's full-rate residual standard deviation."""
    if not isinstance(plant, Plant):
        raise TypeError(f"invalid plant = {plant!r:.60}: expected a frictionlab.Plant")
    p = protocol(data, **protocol_options)
    F = filtered_map(p, getattr(plant.friction, "terms", None),
                     after_lead(simulate_motion(plant.friction._handle, *drive(p))["friction"]))
    u_pred = plant.mass_kg * p.a + F
    rel = None if data.u is None else relerr(p.decimated(p.u), p.decimated(u_pred))
    lo = hi = None
    if band is not None:
        try:
            names, cov = list(band["linear"]), np.asarray(band["covariance"], dtype=float)
            s, period = float(band["residual_std_n"]), float(band["map_period_m"])
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"invalid prediction_band: {e}") from None
        if cov.shape != (len(names), len(names)) or not (math.isfinite(s) and s >= 0):
            raise InputError(f"invalid prediction_band: a covariance of shape {cov.shape} for {len(names)} "
                             f"parameters, residual_std_n = {s!r}")
        W = columns_by_name(p, names, period)
        half = 1.96 * np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", W, cov, W), 0.0) + s * s)
        lo, hi = u_pred - half, u_pred + half
    return Prediction(t=p.t, u_pred=u_pred, friction_n=F, relerr_percent=rel, first_row=len(data.t) - len(p.t),
                      u_lo=lo, u_hi=hi)
