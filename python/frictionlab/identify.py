"""Friction identification from measured data.

* Stribeck fits from steady-state (velocity, friction) pairs: the polynomial curve (12) by linear
  least squares, the exponential curve (5) by bounded nonlinear least squares (scipy).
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

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Optional, Tuple

import numpy as np

from . import _core
from ._errors import InputError
from .models import GMS, ExponentialStribeck
from .stribeck_fit import least_squares_polynomial

__all__ = ["fit_exponential_stribeck", "fit_polynomial_stribeck", "identify_gms", "IdentificationResult",
           "read_motion_csv", "smooth_displacement"]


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


def read_motion_csv(path) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """DATA.csv with the header ``t,x,friction`` (s, m, N): strictly increasing t, finite values, motion."""
    from .io import read_csv_columns

    c = read_csv_columns(path, ["t", "x", "friction"])
    t, x, f = c["t"], c["x"], c["friction"]
    _validate_motion(t, x, f, str(path))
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


def _validate_motion(t, x, f, where="data"):
    if len(t) < 50:
        raise InputError(f"invalid {where}: {len(t)} samples; at least 50 are needed to identify a GMS model")
    for n, a in (("t", t), ("x", x), ("friction", f)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise InputError(f"invalid {where}: {n}[{bad[0]}] = {a[bad[0]]} is not a finite number")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        raise InputError(f"invalid {where}: t[{bad[0] + 1}] = {t[bad[0] + 1]} does not exceed t[{bad[0]}] = {t[bad[0]]}")
    if np.ptp(x) <= 0:
        raise InputError(f"invalid {where}: x does not move (range 0); friction cannot be identified without motion")
    if np.ptp(f) <= 0:
        raise InputError(f"invalid {where}: the friction force is constant; nothing to identify")


@dataclass(frozen=True)
class IdentificationResult:
    """An identified GMS model and its fit.

    Attributes
    ----------
    model : GMS, or another friction model (:func:`frictionlab.identify_model`)
    rms_error_n : float
        RMS force error on the data it was fitted to [N].
    normalised_rms_error : float
        ``rms_error_n`` divided by the force range of that data.
    heldout_rms_error_n, heldout_normalised_rms_error : float or None
        The same on a second data set, when one was given.
    method : str
    evaluations : int
    seconds : float
    smooth_s : float
        The smoothing window the model was driven with.
    parameters : int or None
        How many free parameters the search fitted (GMS with N blocks: N stiffnesses, N − 1
        fractions, C and the curve's four).
    """

    model: object
    rms_error_n: float
    normalised_rms_error: float
    heldout_rms_error_n: Optional[float]
    heldout_normalised_rms_error: Optional[float]
    method: str
    evaluations: int
    seconds: float
    smooth_s: float = 0.0
    parameters: Optional[int] = None

    def to_dict(self) -> dict:
        """The PARAMS.json layout (accepted by ``frictionlab simulate --params``): for GMS the compact
        layout ``identify`` has always written; for another model its ``[friction]`` table with the
        fit's figures under ``fit``."""
        m = self.model
        if not isinstance(m, GMS):
            fit = {"rms_error": self.rms_error_n, "normalised_rms_error": self.normalised_rms_error,
                   "method": self.method, "evaluations": self.evaluations, "smooth_s": self.smooth_s}
            if self.heldout_rms_error_n is not None:
                fit["heldout_rms_error"] = self.heldout_rms_error_n
                fit["heldout_normalised_rms_error"] = self.heldout_normalised_rms_error
            return {"friction": m.to_dict(), "fit": fit}
        s = m.stribeck
        d = {"k": list(m.stiffness_n_per_m), "alpha": list(m.alpha), "C": m.c_n_per_s,
             "stribeck": {"F_C": s.coulomb_n, "F_S": s.static_n, "V_S": s.stribeck_velocity_m_per_s, "sigma_S": s.shape},
             "rms_error": self.rms_error_n, "normalised_rms_error": self.normalised_rms_error,
             "method": self.method, "evaluations": self.evaluations, "smooth_s": self.smooth_s}
        if self.heldout_rms_error_n is not None:
            d["heldout_rms_error"] = self.heldout_rms_error_n
        return d

    def save(self, path) -> Path:
        """Write :meth:`to_dict` as JSON."""
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=2))
        return path


class _Space:
    """The unconstrained search coordinates of a GMS model with N blocks, and their bounds."""

    def __init__(self, blocks: int, t, x, f):
        self.n = blocks
        fmax = float(np.percentile(np.abs(f), 99))
        dt = np.diff(t)
        v = np.abs(np.diff(x) / dt)
        travel = float(np.ptp(x))
        self.dim = 2 * blocks + 4
        lo, hi = [], []
        # log k_i: from a force scale over [1e-7 m, travel]
        lo += [math.log(max(fmax, 1e-9) / max(travel, 1e-9) * 0.1)] * blocks
        hi += [math.log(max(fmax, 1e-9) / 1e-7)] * blocks
        lo += [-3.0] * (blocks - 1)
        hi += [3.0] * (blocks - 1)
        vmax = float(np.percentile(v, 99)) or 1e-3
        lo += [math.log(fmax * 1e-2), math.log(fmax * 1e-3), math.log(fmax * 1e-3), math.log(vmax * 1e-3), math.log(0.2)]
        hi += [math.log(fmax * 1e4), math.log(fmax * 2.0), math.log(fmax * 2.0), math.log(vmax * 2.0), math.log(5.0)]
        self.lo, self.hi = np.array(lo), np.array(hi)

    def model(self, p) -> GMS:
        n = self.n
        k = np.exp(p[:n])
        a = np.concatenate([p[n:2 * n - 1], [0.0]])
        alpha = np.exp(a - a.max())
        alpha /= alpha.sum()
        lc, lfc, ldf, lvs, lsig = p[2 * n - 1:]
        curve = ExponentialStribeck(coulomb_n=math.exp(lfc), static_n=math.exp(lfc) + math.exp(ldf),
                                    stribeck_velocity_m_per_s=math.exp(lvs), shape=math.exp(lsig))
        # renormalise against round-off so Σα = 1 passes the model's check
        alpha = alpha / alpha.sum()
        return GMS(stiffness_n_per_m=k, alpha=alpha, c_n_per_s=math.exp(lc), stribeck=curve)


def _read_off(t, x, f) -> dict:
    """Scales read off the data, the starting point of every model's search: the Coulomb level, the
    static peak and the Stribeck velocity (robust statistics of |F| against speed), and the total
    presliding stiffness (the force/displacement slope just after each reversal, where every element
    sticks)."""
    v = np.gradient(x, t)
    speed = np.abs(v)
    af = np.abs(f)
    # robust statistics rather than a curve fit: a motion is rarely steady enough for one
    fc = float(np.median(af[speed >= np.percentile(speed, 80)]))
    fs = max(float(np.percentile(af, 99)), 1.05 * fc)
    # V_S: the speed below which friction is, on average, above F_C + (F_S - F_C)/e
    thr = fc + (fs - fc) / math.e
    order = np.argsort(speed)
    above = af[order] > thr
    vs = float(speed[order][np.flatnonzero(above)[-1]]) if above.any() else float(np.median(speed))
    slopes = []
    for r in np.flatnonzero(np.diff(np.sign(v)) != 0):
        seg = slice(r + 1, min(r + 1 + max(5, len(t) // 400), len(t)))
        dx = x[seg] - x[r]
        if np.ptp(dx) > 0:
            slopes.append(np.polyfit(dx, f[seg] - f[r], 1)[0])
    k_total = float(np.median(slopes)) if slopes else float(np.ptp(f) / max(np.ptp(x), 1e-12)) * 10
    return {"coulomb_n": max(fc, 1e-9), "static_n": fs, "stribeck_velocity_m_per_s": max(vs, 1e-9),
            "stiffness_n_per_m": abs(k_total) or 1.0,
            "force_n": float(np.percentile(af, 99)) or 1e-9,
            "speed_m_per_s": float(np.percentile(np.abs(np.diff(x) / np.diff(t)), 99)) or 1e-3,
            "travel_m": float(np.ptp(x))}


def _initial_guess(space: _Space, t, x, f) -> np.ndarray:
    """A starting point read off the data (:func:`_read_off`): the Stribeck curve's levels, the total
    presliding stiffness split 2:1 from the first block to the last, equal fractions, and C from a
    20 ms lag."""
    n = space.n
    d = _read_off(t, x, f)
    curve = ExponentialStribeck(coulomb_n=d["coulomb_n"], static_n=d["static_n"],
                                stribeck_velocity_m_per_s=d["stribeck_velocity_m_per_s"], shape=1.0)
    w = np.linspace(2.0, 1.0, n)
    k = d["stiffness_n_per_m"] * w / w.sum()
    p = np.concatenate([np.log(k), np.zeros(n - 1),
                        [math.log(curve.static_n / 0.02), math.log(curve.coulomb_n),
                         math.log(max(curve.static_n - curve.coulomb_n, 1e-3 * curve.static_n)),
                         math.log(curve.stribeck_velocity_m_per_s), math.log(curve.shape)]])
    return np.clip(p, space.lo, space.hi)


def _simulate_batch(space: _Space, P, t, x):
    """The friction of each point's model driven by x, in one parallel batch; None where a point is
    not a valid model."""
    models, ok = [], []
    for p in P:
        try:
            models.append(space.model(p)._handle)
            ok.append(True)
        except ValueError:
            ok.append(False)
    sims = (_core.simulate_motion_batch(models, t, x) if len(models) > 1
            else [_core.simulate_motion(models[0], t, x)["friction"]] if models else [])
    it = iter(sims)
    return [next(it) if good else None for good in ok]


def _rms_batch(space: _Space, P, t, x, f):
    out = np.full(len(P), np.inf)
    for i, F in enumerate(_simulate_batch(space, P, t, x)):
        if F is not None:
            e = float(np.sqrt(np.mean((F - f) ** 2)))
            out[i] = e if math.isfinite(e) else np.inf
    return out


def _search(space: _Space, cost_batch, guess, *, method: str, seed: int, swarm: int, iterations: int,
            progress: bool, maxfev: int = 3000, starts_from_swarm: int = 3, with_candidates: bool = False):
    """Minimise ``cost_batch`` (a list of points -> their costs, evaluated together) over the space's
    box: PSO from ``guess`` and a seeded swarm, then Nelder-Mead from the three best; or Nelder-Mead
    alone from ``guess`` and three seeded random points. Returns (best point, its cost, evaluations),
    and with ``with_candidates`` every polished point with its cost, best first."""
    from scipy.optimize import minimize

    rng = np.random.default_rng(seed)
    evals = 0
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=(iterations if method == "pso" else 0) + 1, desc=f"identify ({method})", leave=False)

    def objective(p):
        nonlocal evals
        evals += 1
        return cost_batch([p])[0]

    lo, hi = space.lo, space.hi
    if method == "pso":
        # global-best PSO with the constriction coefficients of Clerc & Kennedy (2002)
        w, c1, c2 = 0.7298, 1.49618, 1.49618
        P = lo + rng.random((swarm, space.dim)) * (hi - lo)
        P[0] = guess
        V = (rng.random((swarm, space.dim)) - 0.5) * (hi - lo) * 0.2
        cost = cost_batch(P)
        evals += swarm
        best_p, best_c = P.copy(), cost.copy()
        g = int(np.argmin(best_c))
        for _ in range(iterations):
            r1, r2 = rng.random((2, swarm, space.dim))
            V = w * V + c1 * r1 * (best_p - P) + c2 * r2 * (best_p[g] - P)
            P = np.clip(P + V, lo, hi)
            cost = cost_batch(P)
            evals += swarm
            better = cost < best_c
            best_p[better], best_c[better] = P[better], cost[better]
            g = int(np.argmin(best_c))
            if bar is not None:
                bar.update()
        order = np.argsort(best_c)
        starts = [best_p[i] for i in order[:starts_from_swarm]]
    else:
        starts = [guess] + [lo + rng.random(space.dim) * (hi - lo) for _ in range(3)]
    best = None
    found = []
    for p0 in starts:
        sol = minimize(objective, p0, method="Nelder-Mead", bounds=list(zip(lo, hi)),
                       options={"maxfev": maxfev, "xatol": 1e-6, "fatol": 1e-9, "adaptive": True})
        found.append((sol.x, float(sol.fun)))
        if best is None or sol.fun < best.fun:
            best = sol
    if bar is not None:
        bar.update()
        bar.close()
    if with_candidates:
        return best.x, float(best.fun), evals, sorted(found, key=lambda c: c[1])
    return best.x, float(best.fun), evals


def _fd_jacobian(space: _Space, p, simulate, n: int):
    """d simulate(p)/dp by central differences, every probe in one call of ``simulate`` (points ->
    their n-sample outputs, None for an invalid model: one parallel batch); a column is 0 where a
    probe left the valid models. Returns (J, steps)."""
    dim = space.dim
    steps = 1e-4 * np.maximum(1.0, np.abs(p))
    eye = np.eye(dim)
    sims = simulate([p + sgn * steps[j] * eye[j] for j in range(dim) for sgn in (1.0, -1.0)])
    cols = []
    for j in range(dim):
        fp, fm = sims[2 * j], sims[2 * j + 1]
        cols.append(np.zeros(n) if fp is None or fm is None else (fp - fm) / (2 * steps[j]))
    return np.column_stack(cols), steps


def _least_squares_fit(space: _Space, p0, t, x, f, max_nfev: int = 40):
    """Bounded trust-region least squares (scipy) on ``F_θ − f`` from p0, the Jacobian by
    :func:`_fd_jacobian`. Returns (point, RMS, model runs)."""
    from scipy.optimize import least_squares

    runs = 0

    def simulate(P):
        nonlocal runs
        runs += len(P)
        return _simulate_batch(space, P, t, x)

    def fun(p):
        F = simulate([p])[0]
        return np.full(len(f), 1e3) if F is None else F - f

    sol = least_squares(fun, np.clip(p0, space.lo, space.hi), jac=lambda p: _fd_jacobian(space, p, simulate, len(f))[0],
                        bounds=(space.lo, space.hi), method="trf", x_scale="jac", max_nfev=max_nfev)
    return sol.x, float(np.sqrt(np.mean(sol.fun ** 2))), runs  # sol.fun: the residual at sol.x


def _checked_data(t, x, friction, blocks):
    """t, x and friction as float arrays, checked (shape, finiteness, motion), and ``blocks >= 1``."""
    t, x, f = (np.ascontiguousarray(a, dtype=float) for a in (t, x, friction))
    if not (t.ndim == x.ndim == f.ndim == 1 and len(t) == len(x) == len(f)):
        raise InputError("invalid data: t, x and friction must be 1-D and equally long")
    _validate_motion(t, x, f)
    if int(blocks) < 1:
        raise InputError(f"invalid blocks = {blocks}: must be >= 1")
    return t, x, f


def _smoothed(t, x, smooth_s):
    """x smoothed over ``smooth_s`` (checked: finite, >= 0) to drive the model with."""
    if not (math.isfinite(smooth_s) and smooth_s >= 0):
        raise InputError(f"invalid smooth_s = {smooth_s}: must be a finite number >= 0")
    return smooth_displacement(t, x, smooth_s)


def _heldout_error(model, heldout, smooth_s: float):
    """``(rms, rms / force range)`` of ``model`` driven by a held-out ``(t, x, friction)``, x
    smoothed as the fit's was."""
    ht, hx, hf = (np.ascontiguousarray(a, dtype=float) for a in heldout)
    _validate_motion(ht, hx, hf, "held-out data")
    hx = smooth_displacement(ht, hx, smooth_s)
    r = _core.simulate_motion(model._handle, ht, hx)["friction"] - hf
    rms = float(np.sqrt(np.mean(r ** 2)))
    return rms, rms / float(np.ptp(hf))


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
    t, x, f = _checked_data(t, x, friction, blocks)
    if method not in ("lsq", "pso", "nelder-mead"):
        raise InputError(f"invalid method = {method!r}: expected 'lsq', 'pso' or 'nelder-mead'")
    x = _smoothed(t, x, smooth_s)
    space = _Space(int(blocks), t, x, f)
    guess = _initial_guess(space, t, x, f)
    if method == "lsq":
        best_p, rms, evals = _least_squares_fit(space, guess, t, x, f)
    else:
        best_p, rms, evals = _search(space, lambda P: _rms_batch(space, P, t, x, f), guess, method=method, seed=seed,
                                     swarm=swarm, iterations=iterations, progress=progress)
    model = space.model(best_p)
    h_rms, h_norm = _heldout_error(model, heldout, smooth_s) if heldout is not None else (None, None)
    return IdentificationResult(model=model, rms_error_n=rms, normalised_rms_error=rms / float(np.ptp(f)),
                                heldout_rms_error_n=h_rms, heldout_normalised_rms_error=h_norm, method=method,
                                evaluations=evals, seconds=time.perf_counter() - t0, smooth_s=float(smooth_s),
                                parameters=space.dim)
