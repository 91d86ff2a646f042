"""Inverse dynamics linear in its parameters, by least squares: the EMPS benchmark's IDIM-LS reference
model (Janot, Gautier & Brunot, 2019),

    u = M x'' + F_v x' + F_c sgn(x') + offset,

on the regressors [x'', x', sgn x', 1] of :func:`frictionlab.identify.protocol.protocol`, and its
asymmetric variant (five parameters, no offset: [x'', x'+, sgn+, x'-, sgn-], the regressors split by the
sign of x' before decimation). The published baseline every dynamic model is measured against.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Sequence

import numpy as np

from .._errors import InputError
from .metrics import relerr
from .protocol import Protocol, protocol
from .record import Record

__all__ = ["IdimFit", "idim_ls"]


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


def idim_ls(data: Record, *, asymmetric: bool = False, train: Optional[Sequence[bool]] = None,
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
