"""Friction identification from a displacement/friction record.

* GMS identification from a time series of displacement and friction force (a tribometer, or a
  stage with a force estimate): the parameters that make the model, driven by the measured motion
  (linear between samples, solved exactly), reproduce the measured force. Least squares from a
  guess read off the data (scipy's trust-region solver, the default), Nelder-Mead (scipy) or
  particle swarm optimisation (written here: scipy has none, and the PSO packages on PyPI are not
  maintained; it is vectorised over the swarm with the parallel batch of the core).

The search runs in an unconstrained parameterisation, so every candidate is a valid model:
log k_i, α = softmax(a_1..a_{N-1}, 0) (Σα = 1 exactly), log C, log F_C, F_S = F_C + exp(p),
log V_S, log σ_S; bounds are boxes in those coordinates, derived from the data's scales.
"""
from __future__ import annotations

import math
import time
from typing import Literal, Tuple

import numpy as np

from .._core import simulate_motion
from .._errors import InputError
from ..io.table import read_csv_columns
from .engine import least_squares_fit, rms_costs, run_models, search
from .metrics import rms
from .record import check_columns
from .result import IdentificationResult
from .spaces import GmsSpace, initial_guess

__all__ = ["identify_gms", "IdentificationResult", "read_motion_csv", "smooth_displacement", "fit_record",
           "heldout_error", "checked_data", "smoothed", "validate_motion"]


def read_motion_csv(path) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """DATA.csv with the header ``t,x,friction`` (s, m, N): strictly increasing t, finite values, motion."""

    c = read_csv_columns(path, ["t", "x", "friction"])
    t, x, f = c["t"], c["x"], c["friction"]
    validate_motion(t, x, f, str(path))
    return t, x, f


def smooth_displacement(t, x, window_s: float):
    """Savitzky-Golay smoothing (quadratic) of x over ``window_s`` seconds; non-uniform samples are
    resampled to their median step, smoothed and interpolated back. ``window_s = 0`` returns x.

    Why: the model is driven by the velocity between samples, and sub-micrometre noise on x at kHz
    rates is millimetres per second of velocity noise, comparable to the Stribeck velocity (measured:
    0.2 µm of noise at 5 kHz took the *true* model's error from 1.0% to 6.3% of the force range; a
    12 ms window brings it back to 1.0%).
    """
    from scipy.signal import savgol_filter

    if window_s <= 0:
        return x
    dt = np.diff(t)
    h = float(np.median(dt))
    n = int(round(window_s / h)) | 1
    if n < 5:
        return x
    if np.allclose(dt, h, rtol=1e-6, atol=0):
        return savgol_filter(x, min(n, len(x) - (1 - len(x) % 2)), 2)
    tu = np.arange(t[0], t[-1] + 0.5 * h, h)
    xu = np.interp(tu, t, x)
    return np.interp(t, tu, savgol_filter(xu, min(n, len(xu) - (1 - len(xu) % 2)), 2))


def validate_motion(t, x, f, where="data"):
    """The checks of a ``t,x,friction`` record (:func:`frictionlab.identify.record.check_columns`): at
    least 50 samples to identify a model, finite, increasing times, motion, a force that varies."""
    check_columns(where, min_samples=50, t=t, x=x, friction=f)


def checked_data(t, x, friction, blocks):
    """t, x and friction as float arrays, checked (:func:`validate_motion`), and ``blocks >= 1``."""
    t, x, f = (np.ascontiguousarray(a, dtype=float) for a in (t, x, friction))
    validate_motion(t, x, f)
    if int(blocks) < 1:
        raise InputError(f"invalid blocks = {blocks}: must be >= 1")
    return t, x, f


def smoothed(t, x, smooth_s):
    """x smoothed over ``smooth_s`` (checked: finite, >= 0) to drive the model with."""
    if not (math.isfinite(smooth_s) and smooth_s >= 0):
        raise InputError(f"invalid smooth_s = {smooth_s}: must be a finite number >= 0")
    return smooth_displacement(t, x, smooth_s)


def heldout_error(model, heldout, smooth_s: float):
    """``(rms, rms / force range)`` of ``model`` driven by a held-out ``(t, x, friction)``, x
    smoothed as the fit's was."""
    ht, hx, hf = (np.ascontiguousarray(a, dtype=float) for a in heldout)
    validate_motion(ht, hx, hf, "held-out data")
    hx = smooth_displacement(ht, hx, smooth_s)
    e = rms(simulate_motion(model._handle, ht, hx)["friction"] - hf)
    return e, e / float(np.ptp(hf))


def fit_record(space, p0, t, x, f, max_nfev: int = 40):
    """Bounded trust-region least squares (:func:`frictionlab.identify.engine.least_squares_fit`) on
    ``F_θ − f`` from p0, the model driven by x. Returns (point, RMS, model runs)."""
    runs = 0

    def residual(P):
        nonlocal runs
        runs += len(P)
        return [None if F is None else F - f for F in run_models(space.model, P, t, x)]

    sol = least_squares_fit(residual, p0, space.lo, space.hi, n=len(f), max_nfev=max_nfev)
    return sol.x, rms(sol.fun), runs  # sol.fun: the residual at sol.x


def identify_gms(t, x, friction, *, blocks: int = 4, method: Literal["lsq", "pso", "nelder-mead"] = "lsq", seed: int = 0, heldout=None,
                 smooth_s: float = 0.01, swarm: int = 40, iterations: int = 60,
                 progress: bool = False) -> IdentificationResult:
    """Identify a GMS model of ``blocks`` blocks from a displacement/friction time series.

    Parameters
    ----------
    t, x, friction : array_like
        Sample times [s] (strictly increasing, uniform or not), displacement [m], friction [N].
    blocks : int
        N >= 1.
    method : {"lsq", "pso", "nelder-mead"}
        "lsq" (default): bounded trust-region least squares (scipy) from the guess read off the data,
        its Jacobian by central differences in one parallel batch: about 7x faster than "pso" on the
        documented cases, at a held-out error within 1.09x of it (docs/identification.md).
        "pso": a seeded particle swarm over the bounded search box (one particle starts from a guess
        read off the data), then a Nelder-Mead polish of the three best particles.
        "nelder-mead": bounded Nelder-Mead from the data-derived guess and three seeded random points.
    seed : int
        Makes the search reproducible.
    heldout : (t, x, friction), optional
        A second data set: its RMS error is reported too.
    smooth_s : float
        The model is driven by x smoothed over this window (see :func:`smooth_displacement`); the
        data themselves are not changed, and errors are measured against the force as given. 0 disables.
    swarm, iterations : int
        PSO size.
    progress : bool
        Show a progress bar on a terminal.
    """
    t0 = time.perf_counter()
    t, x, f = checked_data(t, x, friction, blocks)
    if method not in ("lsq", "pso", "nelder-mead"):
        raise InputError(f"invalid method = {method!r}: expected 'lsq', 'pso' or 'nelder-mead'")
    x = smoothed(t, x, smooth_s)
    space = GmsSpace(int(blocks), t, x, f)
    guess = initial_guess(space, t, x, f)
    if method == "lsq":
        best_p, err, evals = fit_record(space, guess, t, x, f)
    else:
        best_p, err, evals = search(space.lo, space.hi, lambda P: rms_costs(run_models(space.model, P, t, x), f),
                                    guess, method=method, seed=seed, swarm=swarm, iterations=iterations,
                                    progress=progress)
    model = space.model(best_p)
    h_rms, h_norm = heldout_error(model, heldout, smooth_s) if heldout is not None else (None, None)
    return IdentificationResult(model=model, rms_error_n=err, normalised_rms_error=err / float(np.ptp(f)),
                                heldout_rms_error_n=h_rms, heldout_normalised_rms_error=h_norm, method=method,
                                evaluations=evals, seconds=time.perf_counter() - t0, smooth_s=float(smooth_s),
                                parameters=space.dim)
