"""The position map's identification: what order a record resolves, the smoothness penalty and its
choice by folds, and a series' table.

A map is identified as a harmonic series ``P(x) = Σ_k a_k cos(2πk x/L) + b_k sin(2πk x/L)``, its columns
decimated like every other column (so the decimation's low-pass acts on the map as on the force: at
speed a high order is filtered out of both). A periodic table of K points is that series at its points
(:func:`series_table`): a table cannot hold more than K/2 orders, and a record cannot show more than it
resolves (:func:`resolvable_order`), so the table's K values are determined by the series' 2n
coefficients, not fitted one by one (8192 free values from a few thousand decimated rows would fit the
noise or, penalised, be this series with extra steps).

**The order a record resolves.** A decimated row moving at speed v sees order k only if the map's
frequency there, ``|v| k/L``, is inside the protocol's pass band (the Butterworth cutoff, and with
decimation the decimation filter's edge, 0.8 of the decimated Nyquist rate); and the rows that see it
must sample the period densely enough, no gap between their positions (modulo L) wider than half the
order's wavelength, ``L/(2k)``. :func:`resolvable_order` is the highest order that passes both.

**Smoothness.** The penalty is the map's roughness ``∫ P''² dx ∝ Σ_k k⁴ (a_k² + b_k²)``, weighted by
``λ · s · (k/n)⁴`` with s the mean squared norm of the map's columns on the training rows and n the
highest order: λ is dimensionless and the same λ penalises the top order alike whatever n. It is
chosen by cross-validation (:func:`choose_smoothness`): the training rows split into folds (records
in groups, or contiguous segments of one record with the guard of :func:`.validate.fold_rows`), the
linear parameters refitted on each fold's rest for each λ of :data:`SMOOTHNESS_GRID` with the model's
own parameters held at a first fit's, and the λ of the least mean held-out error. (Not the one-standard-
error rule the model comparison uses: the folds of a motor's runs differ by more than the penalty's
whole effect, so the rule took the strongest penalty of the grid on the ODrive runs, a map shrunk by
half, at a held-out error 4 points worse than the least.) The model is then refitted at that λ.
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .._errors import InputError
from ..models.terms import harmonic_map
from .protocol import Protocol
from .regressors import DEFAULT_HARMONICS, drive_position

__all__ = ["SMOOTHNESS_GRID", "pass_band_hz", "resolvable_order", "roughness_weights", "choose_smoothness",
           "series_table", "map_column_indices", "map_order", "inner_folds"]

#: The smoothness weights the folds choose from (dimensionless; the module docs).
SMOOTHNESS_GRID = tuple(10.0 ** e for e in range(-8, 5))
#: The smoothness weight of the first fit, before the folds choose.
FIRST_SMOOTHNESS = 1e-3


def pass_band_hz(p: Protocol, cutoff_hz: float) -> float:
    """The highest frequency a decimated column keeps: the Butterworth cutoff, and with decimation the
    decimation filter's edge (0.8 of the decimated Nyquist rate)."""
    f = float(cutoff_hz)
    if p.decimation > 1:
        f = min(f, 0.8 * 0.5 / (p.period_s * p.decimation))
    return f


def _largest_gap(x_mod: np.ndarray, period: float) -> float:
    if len(x_mod) < 2:
        return period
    xs = np.sort(x_mod)
    return float(np.max(np.diff(np.concatenate([xs, [xs[0] + period]]))))


def resolvable_order(protos: Sequence[Protocol], period_m: float, cutoff_hz: float) -> int:
    """The highest harmonic order the records resolve over ``period_m`` (the module docs; 0 if not even
    the first)."""
    xs, vs, fp = [], [], []
    for p in protos:
        xs.append(np.mod(p.decimated(drive_position(p)), period_m))
        vs.append(np.abs(p.decimated(p.v)))
        fp.append(np.full(len(xs[-1]), pass_band_hz(p, cutoff_hz)))
    x, v, f = np.concatenate(xs), np.concatenate(vs), np.concatenate(fp)

    def ok(k: int) -> bool:
        seen = v * k / period_m < f
        return _largest_gap(x[seen], period_m) <= period_m / (2 * k)

    if not ok(1):
        return 0
    lo, hi = 1, 2
    while ok(hi) and hi < len(x) // 2:
        lo, hi = hi, 2 * hi
    while hi - lo > 1:  # ok(lo), not ok(hi)
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def map_column_indices(names: Sequence[str]) -> Tuple[np.ndarray, np.ndarray]:
    """(the columns of a fit's map coefficients, each one's order) among the linear names."""
    idx, order = [], []
    for i, n in enumerate(names):
        if n.startswith("map_cos_n[") or n.startswith("map_sin_n["):
            idx.append(i)
            order.append(int(n[10:-1]) + 1)
    return np.asarray(idx, dtype=int), np.asarray(order, dtype=float)


def roughness_weights(names: Sequence[str], W_train: np.ndarray, smoothness: float) -> Optional[np.ndarray]:
    """The ridge weight of each linear column (0 off the map): ``λ · s · (k/n)⁴`` (the module docs);
    None without a map or with λ = 0."""
    idx, order = map_column_indices(names)
    if len(idx) == 0 or smoothness == 0:
        return None
    s = float(np.mean(np.sum(W_train[:, idx] ** 2, axis=0)))
    w = np.zeros(len(names))
    w[idx] = smoothness * s * (order / order.max()) ** 4
    return w


def inner_folds(sizes: Sequence[int], train: np.ndarray, protos: Sequence[Protocol], folds: int,
                 cutoff_hz: float) -> List[Tuple[np.ndarray, np.ndarray]]:
    """(fit, score) masks over the stacked rows, inside the training rows: records in groups when
    there are at least ``folds`` records, else contiguous segments of the longest record."""
    from .validate import fold_rows, group_folds

    edges = np.concatenate([[0], np.cumsum(sizes)])
    n = int(edges[-1])
    out = []
    if len(sizes) >= folds:
        out = [(train & f, train & sc) for f, sc in group_folds(sizes, folds)]
    else:
        i = int(np.argmax(sizes))
        for f, s in fold_rows(protos[i], folds, cutoff_hz=cutoff_hz):
            fit, score = train.copy(), np.zeros(n, dtype=bool)
            fit[edges[i]:edges[i + 1]] &= f
            score[edges[i]:edges[i + 1]] = s & train[edges[i]:edges[i + 1]]
            out.append((fit, score))
    return [(f, s) for f, s in out if s.any() and f.sum() > 0]


def choose_smoothness(W: np.ndarray, y: np.ndarray, friction: np.ndarray, names: Sequence[str], masks, *,
                      grid: Sequence[float] = SMOOTHNESS_GRID) -> Dict[str, object]:
    """The smoothness weight the folds choose (the module docs): ``y`` the decimated force, ``friction``
    the model's at its first fit, ``masks`` the (fit, score) row masks. Returns ``{"smoothness": λ,
    "grid": [...], "cv_mean": [...], "cv_se": [...]}`` (the relerr of the force on the score rows, %)."""
    target = y - friction
    if len(masks) < 2:
        raise InputError(f"invalid data: {len(masks)} folds inside the training rows to choose the map's "
                         f"smoothness; two or more are needed (a longer record, or several)")
    errs = np.zeros((len(grid), len(masks)))
    for j, (fit, score) in enumerate(masks):
        A = W[fit]
        G, b = A.T @ A, A.T @ target[fit]
        for i, lam in enumerate(grid):
            w = roughness_weights(names, A, lam)
            beta = np.linalg.lstsq(G + np.diag(w), b, rcond=None)[0]
            r = target[score] - W[score] @ beta
            errs[i, j] = 100.0 * np.linalg.norm(r) / max(np.linalg.norm(y[score]), 1e-300)
    mean, se = errs.mean(axis=1), errs.std(axis=1, ddof=1) / math.sqrt(errs.shape[1])
    chosen = int(np.argmin(mean))
    return {"smoothness": float(grid[chosen]), "grid": [float(g) for g in grid], "cv_mean": mean.tolist(),
            "cv_se": se.tolist(), "folds": len(masks)}


def series_table(cos_n, sin_n, points: int) -> np.ndarray:
    """The series ``cos_n, sin_n`` at ``points`` evenly spaced positions over its period (from 0)."""
    if not (isinstance(points, int) and not isinstance(points, bool) and points >= 3):
        raise InputError(f"invalid map_points = {points!r}: a periodic table needs a whole number K >= 3")
    return harmonic_map(cos_n, sin_n, np.arange(points) / points, 1.0)


def map_order(protos, terms, period_m, harmonics, points, smoothness, cutoff_hz):
    """The map's order and smoothness for ``identify_inverse`` (its docs), checked, and what the fit
    record says of them: ``(harmonics, smoothness, info)``."""
    if "position-map" not in terms:
        for name, v in (("map_points", points), ("map_harmonics", harmonics), ("map_smoothness", smoothness)):
            if v is not None:
                raise InputError(f"invalid {name} = {v!r}: the fit has no position map (add the position-map term)")
        return DEFAULT_HARMONICS, 0.0, {}
    if points is not None and not (isinstance(points, int) and not isinstance(points, bool) and points >= 3):
        raise InputError(f"invalid map_points = {points!r}: a periodic table needs a whole number K >= 3")
    if harmonics is not None and not (isinstance(harmonics, int) and not isinstance(harmonics, bool)
                                      and harmonics >= 1):
        raise InputError(f"invalid map_harmonics = {harmonics!r}: a whole number >= 1")
    limit = resolvable_order(protos, period_m, cutoff_hz)
    if harmonics is None:
        harmonics = DEFAULT_HARMONICS if points is None else min(limit, points // 2)
    if points is not None and harmonics > points // 2:
        raise InputError(f"invalid map_harmonics = {harmonics}: a table of {points} points holds at most "
                         f"{points // 2} orders")
    if harmonics > limit or harmonics < 1:
        raise InputError(f"invalid map_harmonics = {harmonics}: the record resolves orders up to {limit} over "
                         f"the period {period_m:g} (the rows that see an order, moving slowly enough for it to "
                         f"pass the protocol's filters, must leave no gap wider than half its wavelength)")
    if smoothness is None:
        smoothness = 0.0 if (points is None and harmonics <= 8) else "folds"
    elif smoothness != "folds":
        if isinstance(smoothness, bool) or not isinstance(smoothness, (int, float)) or not (
                math.isfinite(smoothness) and smoothness >= 0):
            raise InputError(f"invalid map_smoothness = {smoothness!r}: a number >= 0 or \"folds\"")
    info = {"harmonics": harmonics, "resolvable_order": limit, "period_m": period_m}
    if points is not None:
        info["points"] = points
    if smoothness != "folds":
        info["smoothness"] = float(smoothness)
    return harmonics, smoothness, info
