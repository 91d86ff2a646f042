"""The inverse-dynamics regression's columns: the motion a model is driven by (the protocol's position,
half a sample ahead, with a lead sample), the velocity its viscous terms multiply, and the columns of
the parameters that enter linearly (the mass, the viscous terms, the offset, the position map's
harmonics), by the fit (:mod:`.inverse`) and the prediction (:mod:`.prediction`) alike."""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from .._errors import InputError
from .protocol import Protocol

__all__ = ["TERM_NAMES", "DEFAULT_HARMONICS", "check_terms", "drive_position", "drive", "after_lead",
           "motion_velocity", "linear_columns", "linear_matrix", "map_columns", "map_needs_filter", "filtered_map",
           "columns_by_name"]

#: The terms ``identify_inverse`` can fit, by their command-line names.
TERM_NAMES = ("viscous", "asymmetry", "offset", "position-map")
#: The harmonics of a position map when not given.
DEFAULT_HARMONICS = 3


def check_terms(terms) -> Tuple[str, ...]:
    if isinstance(terms, str):
        terms = [s for s in terms.split(",") if s.strip()]
    out = []
    for s in terms:
        s = s.strip()
        if s not in TERM_NAMES:
            raise InputError(f"invalid terms: {s!r}; expected a comma-separated list of {', '.join(TERM_NAMES)}")
        if s not in out:
            out.append(s)
    return tuple(out)


def drive_position(p: Protocol) -> np.ndarray:
    """The position a model is driven by: the protocol's filtered position half a sample ahead,
    ``(x_k + x_{k+1})/2`` (extrapolated at the last sample). A model driven by samples, linear between
    them, sees at t_k the velocity of the segment that ends there; half a sample ahead, that velocity
    is the protocol's central difference ``(x_{k+1} − x_{k−1})/2T`` and the friction is centred on
    t_k as the protocol's acceleration is (the protocol is zero-phase throughout). Driven by the
    samples themselves, every model lagged by half a sample and fitted 0.05 to 0.1 points of relerr
    worse on EMPS."""
    x = np.asarray(p.x, dtype=float)
    out = np.empty_like(x)
    out[:-1] = 0.5 * (x[:-1] + x[1:])
    out[-1] = x[-1] + 0.5 * (x[-1] - x[-2])
    return out


def drive(p: Protocol) -> Tuple[np.ndarray, np.ndarray]:
    """The motion a model is run on: :func:`drive_position` at the protocol's times, with one sample
    more in front, a sample period earlier on the first segment's line, so that the first sample
    already has its velocity (a model's motion starts at rest: without it the first sample's friction
    is its rest value, a spike that decimation spreads over its neighbours: +0.1 point of relerr for
    the baseline). The run's first value is dropped (:func:`after_lead`)."""
    x = drive_position(p)
    t = np.ascontiguousarray(p.t, dtype=float)
    h = t[1] - t[0]
    return np.concatenate([[t[0] - h], t]), np.concatenate([[x[0] - (x[1] - x[0])], x])


def after_lead(F) -> np.ndarray:
    """A run on :func:`drive` without its lead sample."""
    return np.asarray(F)[1:]


def motion_velocity(p: Protocol) -> np.ndarray:
    """The velocity a model run on :func:`drive` sees at each sample (the segment's that ends there):
    what its viscous terms multiply in a prediction."""
    t, x = drive(p)
    return np.diff(x) / np.diff(t)


def linear_columns(p: Protocol, terms, period_m: float, harmonics: int):
    """(names, full-rate columns) of the parameters that enter linearly; the viscous ones on the
    model's own velocity (:func:`motion_velocity`), so a prediction reproduces the fit exactly."""
    names, cols = ["mass_kg"], [p.a]
    v = motion_velocity(p)
    if "viscous" in terms:
        names.append("viscous_n_s_per_m")
        cols.append(v)
    if "asymmetry" in terms:
        names.append("viscous_asymmetry_n_s_per_m")
        cols.append(np.abs(v))
    if "asymmetry" in terms or "offset" in terms:
        names.append("offset_n")
        cols.append(np.ones_like(p.v))
    if "position-map" in terms:
        names += [f"map_cos_n[{k}]" for k in range(harmonics)] + [f"map_sin_n[{k}]" for k in range(harmonics)]
        cols += list(map_columns(p, period_m, harmonics).T)
    return names, cols


def map_columns(p: Protocol, period_m: float, harmonics: int) -> np.ndarray:
    """The position map's full-rate columns, cos(k w) for k = 1..n then sin(k w), w = 2π x/L at the
    drive position, each through the position's Butterworth (:meth:`Protocol.filtered`): the map's
    force shows in the record as much in the acceleration (its ripple, m ẍ = u − P(x) at a constant
    current) as in the force, and the acceleration is the filtered position's; a column left
    unfiltered while ẍ is filtered makes the fitted map the true one times the filter's gain at the
    map's frequency (a map fitted on an ODrive's spin-ups at decimation 4 came out 1.73x too small
    against its measured holding-current map, 1.53x with the filter; benchmarks/odrive_cogging.py).
    Where the map's highest frequency on the record (its top speed times n/L) is below a tenth of the
    cutoff, the filter's gain there differs from 1 by less than 1e-8 and the columns are left as they
    are (:func:`map_needs_filter`): filtering them would only add its end transients."""
    w = 2.0 * math.pi * drive_position(p) / period_m
    k = np.arange(1, harmonics + 1)
    cols = np.concatenate([np.cos(np.outer(w, k)), np.sin(np.outer(w, k))], axis=1)
    return p.filtered(cols) if map_needs_filter(p, period_m, harmonics) else cols


def map_needs_filter(p: Protocol, period_m: float, order: int) -> bool:
    """Whether a map of ``order`` over ``period_m`` reaches a tenth of the position filter's cutoff on
    this record (:func:`map_columns`)."""
    return float(np.max(np.abs(p.v))) * order / period_m >= 0.1 * p.cutoff_hz


def filtered_map(p: Protocol, terms, friction_full: np.ndarray) -> np.ndarray:
    """A model's friction on :func:`drive` (lead sample dropped) with its position map seen through the
    position's filter, as the fit's columns see it (:func:`map_columns`): ``F − P + H P`` (a table's
    order taken as K/2)."""
    if terms is None or not (terms.map_cos_n or terms.map_table_n):
        return friction_full
    order = len(terms.map_cos_n) or len(terms.map_table_n) // 2
    if not map_needs_filter(p, terms.map_period_m, order):
        return friction_full
    P = terms.map_at(drive_position(p))
    return friction_full - P + p.filtered(P)


def linear_matrix(p: Protocol, terms, period_m: float, harmonics: int) -> np.ndarray:
    """:func:`linear_columns`' columns side by side (full rate)."""
    return np.column_stack(linear_columns(p, terms, period_m, harmonics)[1])


def columns_by_name(p: Protocol, names, period_m: float) -> np.ndarray:
    """The full-rate linear columns of a fit's parameters by their names (:func:`linear_columns`')."""
    v = motion_velocity(p)
    harmonics = max([int(n[10:-1]) + 1 for n in names if n.startswith("map_")] or [0])
    maps = map_columns(p, period_m, harmonics) if harmonics else None
    cols = []
    for n in names:
        if n == "mass_kg":
            cols.append(p.a)
        elif n == "viscous_n_s_per_m":
            cols.append(v)
        elif n == "viscous_asymmetry_n_s_per_m":
            cols.append(np.abs(v))
        elif n == "offset_n":
            cols.append(np.ones_like(p.a))
        elif n.startswith("map_cos_n[") or n.startswith("map_sin_n["):
            k = int(n[10:-1])
            cols.append(maps[:, k] if n.startswith("map_cos") else maps[:, harmonics + k])
        else:
            raise InputError(f"invalid prediction_band: unknown linear parameter {n!r}")
    return np.column_stack(cols)
