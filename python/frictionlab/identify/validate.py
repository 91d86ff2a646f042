"""Does a model generalise? Blocked cross-validation of an inverse-dynamics identification, and the
rule that picks the model to recommend.

**Folds.** The record's decimated samples are cut into ``k`` contiguous segments (default 5). Fold
``i``'s model is fitted on every sample outside segment ``i`` and a guard on either side of it, then
driven over the whole record (its memory continuous, as the fit's is) and scored on segment ``i``'s
samples alone. The guard is the support of the protocol's filters (the position's zero-phase
Butterworth, the two central differences and decimation's zero-phase Chebyshev: every decimated sample
within it of the segment depends on the segment's raw samples), so no training sample has seen the
segment it is scored on. The error of a fold is the benchmark's relerr on its segment; a model's
cross-validated error is the mean over the folds, with the worst and the standard error (the folds'
standard deviation over √k).

**Selection** (:func:`select`): the simplest model (fewest parameters) whose cross-validated error is
within one standard error of the best model's (the "one-standard-error rule" of Breiman et al.,
*Classification and Regression Trees*, 1984; Hastie, Tibshirani & Friedman, *The Elements of
Statistical Learning*, §7.10), among the models no flag excludes (:func:`flags`: a parameter the
record does not pin down, a trade-off with the mass). A coordinate the search leaves at a bound is
held there and not counted, so such a model competes as the model without that freedom.

**Reduction** (:func:`reduction`): a flagged model is refitted without the freedom its flags name
before it competes. Not at the values it was fitted to (a value fitted on the whole record would leak
into the folds and leave the model as flexible as before), but at values that remove the freedom:

* a presliding stiffness not pinned down (LuGre's, the elasto-plastic model's or Dahl's σ₀, a single
  GMS block's or Maxwell-slip element's k): the record does not resolve presliding, and the model's
  stiff limit (σ₀, k → ∞, σ₁ → 0) is the static model with its curve: the ``static`` row;
* a GMS or Maxwell-slip model of N > 1 elements with an element's parameter not pinned down (or the
  mass trading off against one): the model of N − 1 elements (the block removed, its own row);
* a Stribeck curve not pinned down: first its shape held at 1 (Tustin's exponential), then, if it is
  still not pinned, the Stribeck effect removed (F_S − F_C at the floor of its box, V_S at the
  ceiling): a Coulomb–viscous curve;
* LuGre's (or the elasto-plastic model's) micro-damping σ₁ not pinned: held at the floor of its box
  (none); GMS's slip rate C: at its ceiling (the shortest memory, a sample period).

Up to :data:`REDUCTION_ROUNDS` rounds (each refit checked again); a model that is still flagged, or
whose flag names nothing that can be removed (a GMS fraction α, the elasto-plastic breakaway), is left
out of the selection.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Dict, List, Sequence, Tuple

import numpy as np

from .._errors import InputError
from .inverse import InverseFit, identify_inverse
from .protocol import Protocol, matlab_filtfilt, protocol
from .record import Record, is_uniform, resample
from .spaces import coordinate_names, physical_name

__all__ = ["DEFAULT_FOLDS", "CrossValidation", "fold_rows", "record_folds", "guard_rows", "cross_validate", "select",
           "flags", "unpinned", "reduction", "REDUCTION_ROUNDS", "MASS_INFLATION_LIMIT", "PINNED_LIMIT"]

#: The most refits a flagged model's reduction makes before it is left out.
REDUCTION_ROUNDS = 3
#: Folds when not given.
DEFAULT_FOLDS = 5
#: A model parameter whose 95% interval is wider than ±this fraction of its value is not pinned down.
PINNED_LIMIT = 0.5
#: A model trades off against the mass when the mass's standard deviation computed jointly with the
#: model's parameters exceeds this multiple of the one with the model held fixed.
MASS_INFLATION_LIMIT = 2.0


def guard_rows(p: Protocol, cutoff_hz: float = 100.0) -> int:
    """The guard in decimated samples: the support of the protocol's filters (where a unit impulse's
    response stays above 1e-3 of its peak), plus the two central differences' two samples."""
    from scipy import signal

    nyquist = 0.5 / p.period_s
    b, a = signal.butter(4, cutoff_hz / nyquist)
    r = p.decimation
    n = 8 * max(int(math.ceil(40.0 / (cutoff_hz * p.period_s))), 64 * r)
    y = np.zeros(2 * n + 1)
    y[n] = 1.0
    y = matlab_filtfilt(b, a, y)
    bc, ac = signal.cheby1(8, 0.05, 0.8 / r)
    y = matlab_filtfilt(bc, ac, y) if r > 1 else y
    big = np.flatnonzero(np.abs(y) > 1e-3 * np.abs(y).max())
    support = int(max(n - big[0], big[-1] - n)) + 2
    return int(math.ceil(support / r))


def fold_rows(p: Protocol, folds: int, *, cutoff_hz: float = 100.0) -> List[Tuple[np.ndarray, np.ndarray]]:
    """``(train, score)`` boolean masks over the decimated samples for each of ``folds`` contiguous
    segments (the module docs)."""
    if not (isinstance(folds, int) and not isinstance(folds, bool) and folds >= 2):
        raise InputError(f"invalid folds = {folds!r}: a whole number >= 2")
    n = len(p.decimated_times())
    g = guard_rows(p, cutoff_hz)
    most = n // (2 * g + 20)
    if most < 2:
        raise InputError(f"invalid data: the record's {n} decimated samples are too short for folds = {folds} "
                         f"(two folds need {2 * (2 * g + 20)}: each segment 20 samples besides a guard of {g} on "
                         f"either side)")
    if folds > most:
        raise InputError(f"invalid folds = {folds}: the record's {n} decimated samples allow at most {most} folds "
                         f"(each segment needs 20 samples besides a guard of {g} on either side)")
    out = []
    for seg in np.array_split(np.arange(n), folds):
        score = np.zeros(n, dtype=bool)
        score[seg] = True
        train = np.ones(n, dtype=bool)
        train[max(seg[0] - g, 0):min(seg[-1] + g + 1, n)] = False
        out.append((train, score))
    return out


@dataclass(frozen=True)
class CrossValidation:
    """A model's folds: each fold's relerr on its segment [%] and seconds, and each fold's fit."""

    errors: Tuple[float, ...]
    seconds: Tuple[float, ...]
    fits: Tuple[InverseFit, ...] = field(repr=False, compare=False)

    @property
    def mean(self) -> float:
        return float(np.mean(self.errors))

    @property
    def worst(self) -> float:
        return float(np.max(self.errors))

    @property
    def se(self) -> float:
        """The standard error of the mean: the folds' standard deviation (ddof = 1) over √k."""
        return float(np.std(self.errors, ddof=1) / math.sqrt(len(self.errors)))

    def to_dict(self) -> dict:
        return {"folds": len(self.errors), "relerr_percent": list(self.errors), "mean": self.mean,
                "worst": self.worst, "se": self.se, "seconds": list(self.seconds)}


def record_folds(records: Sequence[Record], folds: int, **protocol_options) -> List[Tuple[np.ndarray, np.ndarray]]:
    """``(train, score)`` masks over several records' stacked decimated rows: the records in ``folds``
    groups of consecutive ones (as equal as they divide; ``folds = len(records)``: leave one record
    out), each fold fitted on the other groups and scored on its own. No guard is needed: the records
    are filtered apart."""
    n = len(records)
    if not (isinstance(folds, int) and not isinstance(folds, bool) and 2 <= folds <= n):
        raise InputError(f"invalid folds = {folds!r}: a whole number from 2 to the {n} records")
    sizes = [len(protocol(r if is_uniform(r.t) else resample(r)[0], **protocol_options).decimated_times())
             for r in records]
    return group_folds(sizes, folds)


def group_folds(sizes: Sequence[int], folds: int) -> List[Tuple[np.ndarray, np.ndarray]]:
    """``(train, score)`` masks over stacked rows of records of ``sizes`` rows each: the records in
    ``folds`` groups of consecutive ones (:func:`record_folds`, which checks ``folds``)."""
    edges = np.concatenate([[0], np.cumsum(sizes)])
    out = []
    for group in np.array_split(np.arange(len(sizes)), folds):
        score = np.zeros(edges[-1], dtype=bool)
        score[edges[group[0]]:edges[group[-1] + 1]] = True
        out.append((~score, score))
    return out


def cross_validate(data, *, folds: int = DEFAULT_FOLDS, starts: Sequence[Sequence[object]] = (),
                   progress=None, masks=None, **fit_options) -> CrossValidation:
    """The blocked cross-validation of :func:`identify_inverse` with ``fit_options`` (its keywords:
    ``model``, ``blocks``, ``terms``, ...): over one record's segments (:func:`fold_rows`), or, for a
    list of records, over groups of consecutive records (:func:`record_folds`). ``starts``: for each
    fold, the models its search also starts from (a smaller model's fold fits,
    :func:`.spaces.nested_start`). ``progress(i)`` after each fold. ``masks``: the folds' ``(train,
    score)`` rows when the caller has made them already (a comparison makes them once for every model)."""
    if "train_fraction" in fit_options or "rows" in fit_options:
        raise InputError("invalid options: cross-validation chooses the training rows itself")
    proto = {k: fit_options[k] for k in ("cutoff_hz", "drop", "decimation") if k in fit_options}
    if masks is not None:
        masks = list(masks)
    elif isinstance(data, Record):
        p = protocol(data if is_uniform(data.t) else resample(data)[0], **proto)
        masks = fold_rows(p, folds, cutoff_hz=proto.get("cutoff_hz", 100.0))
    else:
        masks = record_folds(list(data), folds, **proto)
    errors, seconds, fits = [], [], []
    for i, rows in enumerate(masks):
        t0 = time.perf_counter()
        f = identify_inverse(data, rows=rows, starts=starts[i] if i < len(starts) else (),
                             **{"uncertainty": False, **fit_options})
        errors.append(float(f.relerr_heldout_percent))
        seconds.append(time.perf_counter() - t0)
        fits.append(f)
        if progress is not None:
            progress(i)
    return CrossValidation(tuple(errors), tuple(seconds), tuple(fits))


def flags(fit: InverseFit) -> List[str]:
    """Why a fit should not be recommended: a model parameter the data do not pin down (its 95%
    interval wider than ±PINNED_LIMIT of its value), or a model that trades off against the mass
    (:data:`MASS_INFLATION_LIMIT`). A searched coordinate at a bound of its box is not a flag: the fit
    holds it there already (``fit.at_bound``; it is not counted among the parameters), which is the
    refit without that freedom."""
    out = []
    for k in unpinned(fit):
        v, s = fit.model_values[k], fit.model_std.get(k, 0.0)
        out.append(f"{k} not pinned down (±{100 * 1.96 * s / abs(v) if v else math.inf:.0f}%)")
    if _trades_off(fit):
        joint, alone = fit.mass_std_joint, fit.std["mass_kg"]
        out.append(f"trades off against the mass (its standard deviation {joint / alone:.1f}x with the model's "
                   f"parameters free; most with {fit.mass_partner})")
    return out


def unpinned(fit: InverseFit) -> List[str]:
    """The model parameters whose 95% interval is wider than ±PINNED_LIMIT of their value."""
    return [k for k, v in fit.model_values.items() if not (1.96 * fit.model_std.get(k, 0.0) <= PINNED_LIMIT * abs(v))]


def _trades_off(fit: InverseFit) -> bool:
    joint, alone = fit.mass_std_joint, fit.std.get("mass_kg", 0.0)
    return joint is not None and alone > 0 and joint > MASS_INFLATION_LIMIT * alone


_CURVE = ("stribeck.coulomb_n", "stribeck.static_n", "stribeck.stribeck_velocity_m_per_s", "stribeck.shape",
          "stribeck.excess_n")
#: A presliding stiffness: not pinned, the model is its stiff limit, the static model.
_PRESLIDING = ("sigma0_n_per_m", "stiffness_n_per_m[0]")
#: What a parameter not pinned down is held at (the module docs), the curve's apart.
_REMOVE = {"sigma1_n_s_per_m": "floor", "c_n_per_s": "ceiling"}


def reduction(fit: InverseFit, kind: str, elements: int = 1):
    """How to refit a flagged ``fit`` (a ``kind`` model of ``elements`` elements) without the freedom
    its flags name (the module docs): ``{"model": "static"}`` (its stiff limit), ``{"elements": N −
    1}``, ``{"hold": {parameter: value}}`` (what it held already and more, for
    :func:`.inverse.identify_inverse`'s ``hold``), or None when nothing more can be removed (or nothing
    is flagged)."""
    names = unpinned(fit)
    partner = fit.mass_partner if _trades_off(fit) else None
    if partner:
        names.append(physical_name(partner) or partner)
    if not names:
        return None
    if kind != "static" and any(n in _PRESLIDING and (elements == 1 or n == "sigma0_n_per_m") for n in names):
        return {"model": "static"}
    if elements > 1 and any("[" in n or n.startswith("logit alpha") for n in names):
        return {"elements": elements - 1}
    held = dict(fit.protocol_options.get("held", {}))
    hold = dict(held)
    holdable = {physical_name(c) for c in coordinate_names(kind, elements)} - {"", "viscous_n_s_per_m"}
    for n in names:
        if n in _CURVE:  # in stages: the shape first; the Stribeck effect in a later round
            if "stribeck.shape" not in held:
                hold["stribeck.shape"] = 1.0
            else:
                hold.update({"stribeck.excess_n": "floor", "stribeck.stribeck_velocity_m_per_s": "ceiling"})
        elif n in _REMOVE:
            hold[n] = _REMOVE[n]
    hold = {k: v for k, v in hold.items() if k in holdable}
    return {"hold": hold} if hold != held else None


def select(rows: Sequence[Dict[str, object]]) -> Dict[str, object]:
    """The recommendation among ``rows`` (dicts with ``model``, ``parameters``, ``cv_mean``, ``cv_se`` and
    ``flags``): the one-standard-error rule over the unflagged rows (all rows if every one is flagged).
    Returns ``{"model", "rule", "best_cv", "threshold", "runner_up"}``."""
    pool = [r for r in rows if not r["flags"]] or list(rows)
    if not pool:
        raise InputError("invalid rows: nothing to select from")
    best = min(pool, key=lambda r: r["cv_mean"])
    threshold = best["cv_mean"] + best["cv_se"]
    within = sorted((r for r in pool if r["cv_mean"] <= threshold), key=lambda r: (r["parameters"], r["cv_mean"]))
    chosen = within[0]
    others = sorted((r for r in pool if r is not chosen), key=lambda r: (r["cv_mean"] > threshold, r["parameters"],
                                                                         r["cv_mean"]))
    excluded = [r["model"] + (f" (reduced to {r['reduced_to']})" if r.get("reduced_to") else "")
                for r in rows if r not in pool]
    rule = (f"the fewest parameters within one standard error of the best cross-validated error "
            f"({best['model']}: {best['cv_mean']:.3f}% + {best['cv_se']:.3f}% = {threshold:.3f}%)"
            + (f"; flagged and left out: {', '.join(excluded)}" if excluded else ""))
    return {"model": chosen["model"], "rule": rule, "best_cv": best["model"], "threshold": threshold,
            "runner_up": others[0]["model"] if others else None}
