"""Identification from what a rig records: the encoder position and the commanded force, ``t,x,u``.

No friction sensor: the plant obeys ``m ẍ = u − F_f``, so the friction is what the command leaves
after inertia, with a mass known only roughly. The method (inverse dynamics with the mass profiled
out):

1. both sides of ``m ẍ = u − F`` are filtered by one Gaussian kernel w of standard deviation
   ``smooth_s``: ``m (w'' * x) = w * u − w * F``. Convolving with a smooth kernel commutes with
   differentiation (by parts), so ``w'' * x`` is exactly the filtered acceleration and the equation
   holds filtered as it does raw; a Savitzky–Golay pair (second derivative of x, smoothing of u) is
   not consistent in that way and biased the mass by +0.6% to +3.7% (windows of 15 to 51 samples)
   even on noise-free data. u is first moved half a sample earlier (the command recorded at t_k is
   held over the sample that follows, so the force about t_k is the mean of u_{k−1} and u_k). The
   residual is taken where the kernel fits inside the record (4σ from either end);
2. for a candidate GMS model θ, driven by ``w * x`` (exact per-segment solution) and its force
   filtered by w in turn, the mass that fits best is linear least squares,
   ``m(θ) = ⟨a, w*u − w*F_θ⟩ / ⟨a, a⟩`` with ``a = w'' * x``, so the search runs over θ alone and
   minimises the RMS of the residual (variable projection);
3. the search: bounded trust-region least squares over (θ, m) (scipy), with a finite-difference
   Jacobian from one parallel batch, from a guess read off the data (its mass from a linear fit
   ``u ≈ m a + F_C sgn(v) + b v``) and from the best points of a short swarm and simplex
   (identification's own, :func:`frictionlab.identify_gms`); the lowest residual wins;
4. uncertainty (statistical only: a bias of the model or of the smoothing is not in it): the residual's Jacobian in the search coordinates and the mass (central differences,
   one parallel batch), the covariance ``s² (JᵀJ)⁺`` inflated by the residuals' integrated
   autocorrelation time (smoothing correlates neighbouring residuals, so N samples carry fewer than N
   independent errors), mapped to the physical parameters by the delta method; 95% intervals.

A mass needs acceleration: if the data cannot pin it (its interval wider than ±50%), the run stops
with an error that says so.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Dict, Literal, Tuple

import numpy as np

from .._errors import InputError
from ..io.table import read_csv_columns
from ..models.friction import Plant
from .engine import fd_jacobian, least_squares_fit, run_models, search
from .metrics import rms as rms_of
from .motion import heldout_error
from .record import check_columns
from .result import Fit, IdentificationResult
from .spaces import GmsSpace, initial_guess

__all__ = ["identify_from_rig", "RigIdentification", "read_rig_csv", "parameter_names"]

#: Least samples for a t,x,u identification.
MIN_SAMPLES = 200
#: The widest relative 95% interval of the mass that still counts as identified.
MASS_INTERVAL_LIMIT = 0.5


def read_rig_csv(path) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """DATA.csv with the header ``t,x,u`` (s, m, N)."""

    c = read_csv_columns(path, ["t", "x", "u"])
    validate_rig(c["t"], c["x"], c["u"], str(path))
    return c["t"], c["x"], c["u"]


def validate_rig(t, x, u, where="data"):
    """The checks of a ``t,x,u`` record (:func:`frictionlab.identify.record.check_columns`): at least
    :data:`MIN_SAMPLES`, finite, uniformly sampled (x is differentiated twice on the grid), x and u not
    constant."""
    check_columns(where, min_samples=MIN_SAMPLES, uniform=True, t=t, x=x, u=u)


def parameter_names(blocks: int):
    """The physical parameters reported, in order: k_i, alpha_i, C, F_C, F_S, V_S, sigma_S, mass_kg."""
    return ([f"k_{i + 1}" for i in range(blocks)] + [f"alpha_{i + 1}" for i in range(blocks)]
            + ["C", "F_C", "F_S", "V_S", "sigma_S", "mass_kg"])


def _physical(space: GmsSpace, p, m) -> np.ndarray:
    g = space.model(p)
    s = g.stribeck
    return np.concatenate([g.stiffness_n_per_m, g.alpha, [g.c_n_per_s, s.coulomb_n, s.static_n,
                                                          s.stribeck_velocity_m_per_s, s.shape, m]])


@dataclass(frozen=True)
class RigIdentification(Fit):
    """A friction model and a mass identified from ``t,x,u``, with 95% intervals.

    ``intervals`` maps each of :func:`parameter_names` to ``(low, high)``; ``pinned`` to whether its
    interval is within ±50% of its value (the data pin it down) or not.
    """

    identification: IdentificationResult
    mass_kg: float
    intervals: Dict[str, Tuple[float, float]]
    pinned: Dict[str, bool]
    rms_residual_n: float
    correlation_time_samples: float

    @property
    def model(self):
        return self.identification.model

    def plant(self):

        return Plant(mass_kg=self.mass_kg, friction=self.model)

    def to_dict(self) -> dict:
        d = self.identification.to_dict()
        d.update(model="gms", data="t,x,u", mass_kg=self.mass_kg, mass_interval_kg=list(self.intervals["mass_kg"]),
                 intervals={k: list(v) for k, v in self.intervals.items()})
        return d


def gaussian_pair(sigma_s: float, sample_s: float):
    """The smoothing kernel w (a Gaussian of standard deviation ``sigma_s``, truncated at 4σ, summing
    to 1) and its second derivative w'' sampled every ``sample_s``, corrected to be exact on quadratics
    (Σ w'' = 0, Σ w''(τ) τ²/2 = 1); and the half-width in samples."""
    half = max(2, int(math.ceil(4.0 * sigma_s / sample_s)))
    tau = np.arange(-half, half + 1) * sample_s
    g = np.exp(-0.5 * (tau / sigma_s) ** 2)
    w = g / g.sum()
    w2 = g * (tau ** 2 / sigma_s ** 4 - 1.0 / sigma_s ** 2)
    w2 = w2 - w * w2.sum()
    w2 = w2 / float(np.dot(w2, 0.5 * tau ** 2))
    return w, w2, half


class _Filter:
    """w * (·) and w'' * (·) over the record, and the interior where the kernel fits."""

    def __init__(self, sigma_s, sample_s, n):
        self.w, self.w2, self.half = gaussian_pair(sigma_s, sample_s)
        if 2 * self.half + 10 > n:
            raise InputError(f"invalid smooth_s = {sigma_s}: the kernel (±4σ = {2 * self.half + 1} samples) does "
                             f"not fit in the record of {n} samples")
        self.inside = slice(self.half, n - self.half)

    def smooth(self, y):
        return np.convolve(y, self.w, "same")

    def second_derivative(self, y):
        return np.convolve(y, self.w2[::-1], "same")


def _smooth_derivatives(t, x, u, smooth_s):
    filt = _Filter(smooth_s, float(t[1] - t[0]), len(t))
    xs = filt.smooth(x)
    # the command recorded at t_k acts over [t_k, t_k+1) (a zero-order hold): the force about t_k is
    # the mean of the commands either side of it, half a sample earlier than u_k
    u_mid = np.concatenate([u[:1], 0.5 * (u[1:] + u[:-1])])
    return xs, filt.second_derivative(x), filt.smooth(u_mid), filt


def _simulate(space: GmsSpace, P, t, x, filt):
    """The friction of each candidate driven by x (None where a candidate is not a valid model),
    filtered as u is and cut to the interior where the filter fits."""
    return [None if F is None else filt.smooth(F)[filt.inside] for F in run_models(space.model, P, t, x)]


def _profiled(F, a, us, aa):
    """The best mass for a simulated friction F, and the residual u - m a - F."""
    m = float(np.dot(a, us - F)) / aa
    return m, us - m * a - F


def _correlation_time(r) -> float:
    """1 + 2 Σ ρ_k, summed until the autocorrelation first falls below 0.05."""
    r = r - r.mean()
    n = len(r)
    f = np.fft.rfft(r, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    acf = acf / acf[0]
    below = np.flatnonzero(acf < 0.05)
    k = int(below[0]) if below.size else n
    return float(1.0 + 2.0 * acf[1:k].sum())


def identify_from_rig(t, x, u, *, blocks: int = 4, method: Literal["lsq", "pso", "nelder-mead"] = "lsq", seed: int = 0, smooth_s: float = 1e-3,
                      heldout=None, swarm: int = 12, iterations: int = 8, maxfev: int = 300, starts: int = 2,
                      progress: bool = False) -> RigIdentification:
    """Identify a GMS model of ``blocks`` blocks and the mass from a rig's ``t,x,u`` record.

    Parameters
    ----------
    t, x, u : array_like
        Uniform sample times [s], the measured position [m] and the commanded force [N], from an open-
        or closed-loop experiment.
    smooth_s : float
        The standard deviation [s] of the Gaussian kernel that filters both sides (> 0; it must fit
        8 times in the record).
    heldout : (t, x, friction), optional
        A motion and its true friction (a simulation's, say): the identified model's error on it is
        reported, normalised by its range.
    method : {"lsq", "pso", "nelder-mead"}
        How the starting points of the least squares are found besides the data's guess: a short
        swarm with simplexes ("lsq", the default, and "pso"), or simplexes alone ("nelder-mead").
    seed, swarm, iterations, maxfev, progress
        As :func:`frictionlab.identify_gms` (``maxfev`` bounds each Nelder–Mead polish).
    starts : int
        How many of the swarm's best points are polished (Nelder–Mead, then least squares).
    """
    t0 = time.perf_counter()
    t, x, u = (np.ascontiguousarray(v, dtype=float) for v in (t, x, u))
    validate_rig(t, x, u)
    if int(blocks) < 1:
        raise InputError(f"invalid blocks = {blocks}: must be >= 1")
    if method not in ("lsq", "pso", "nelder-mead"):
        raise InputError(f"invalid method = {method!r}: expected 'lsq', 'pso' or 'nelder-mead'")
    if not (math.isfinite(smooth_s) and smooth_s > 0):
        raise InputError(f"invalid smooth_s = {smooth_s}: must be a finite number > 0")
    xs, a_full, us_full, filt = _smooth_derivatives(t, x, u, smooth_s)
    a, us = a_full[filt.inside], us_full[filt.inside]
    aa = float(np.dot(a, a))
    if not aa > 0:
        raise InputError("invalid data: the motion has no acceleration; a mass cannot be identified")
    # a first mass from u ≈ m a + F_C sgn(v) + b v, and the friction it leaves for the guess
    v = np.gradient(xs, t)[filt.inside]
    A = np.column_stack([a, np.sign(v), v])
    m0 = float(np.linalg.lstsq(A, us, rcond=None)[0][0])
    m0 = m0 if m0 > 0 else float(np.ptp(us) / max(np.ptp(a), 1e-12))
    f0 = us_full - m0 * a_full
    space = GmsSpace(int(blocks), t, xs, f0)

    def cost(P):
        out = np.full(len(P), np.inf)
        for i, F in enumerate(_simulate(space, P, t, xs, filt)):
            if F is not None:
                m, r = _profiled(F, a, us, aa)
                e = rms_of(r)
                out[i] = e if (m > 0 and math.isfinite(e)) else np.inf
        return out

    guess = initial_guess(space, t, xs, f0)
    _, _, evals, found = search(space.lo, space.hi, cost, guess, method="pso" if method == "lsq" else method, seed=seed,
                                 swarm=swarm, iterations=iterations,
                                 progress=progress, maxfev=maxfev, starts_from_swarm=starts, with_candidates=True)
    # least squares from the data's guess and from every polished start: the k_i/alpha_i splits make
    # many basins, and a long global search tends to end in a wrong one that least squares cannot
    # leave (measured on the documented chain: with a 40 x 60 swarm and 1000-evaluation simplexes the
    # residual stayed at 3.9-5.0 mN over three seeds; from the guess, 1.31 mN, the hidden parameters' 1.36)
    polished = [_polish(space, p, t, xs, a, us, aa, filt) for p in [guess] + [c[0] for c in found]]
    best_p, mass, r, rms = min(polished, key=lambda c: c[3])
    intervals, pinned, tau = _intervals(space, best_p, mass, r, t, xs, a, filt)
    model = space.model(best_p)
    # the held-out friction driven by its x as given (no smoothing: 0)
    h_rms, h_norm = heldout_error(model, heldout, 0.0) if heldout is not None else (None, None)
    lo, hi = intervals["mass_kg"]
    if not (hi - lo) <= 2 * MASS_INTERVAL_LIMIT * abs(mass):
        raise InputError(f"invalid data: the motion does not pin the mass down (m = {mass:.4g} kg, 95% interval "
                         f"{lo:.4g} to {hi:.4g} kg): it needs more acceleration (RMS {np.sqrt(aa / len(a)):.3g} m/s² "
                         f"after smoothing); use the identification experiment")
    ident = IdentificationResult(model=model, rms_error_n=rms, normalised_rms_error=rms / float(np.ptp(us)),
                                 heldout_rms_error_n=h_rms, heldout_normalised_rms_error=h_norm, method=method,
                                 evaluations=evals + 2 * space.dim + 2, seconds=time.perf_counter() - t0,
                                 smooth_s=float(smooth_s), parameters=space.dim)
    return RigIdentification(identification=ident, mass_kg=mass, intervals=intervals, pinned=pinned,
                             rms_residual_n=rms, correlation_time_samples=tau)


def _jacobian(space, p, t, xs, filt):
    """dF/dp of the filtered friction (:func:`frictionlab.identify.engine.fd_jacobian`)."""
    return fd_jacobian(lambda P: _simulate(space, P, t, xs, filt), p, len(xs[filt.inside]))


def _polish(space, p0, t, xs, a, us, aa, filt):
    """Trust-region least squares (scipy, bounded) on the residual ``u − m a − F_θ`` over (θ, m), from
    the search's best point, with the Jacobian from :func:`_jacobian`. Returns (θ, mass, residual,
    RMS), the start's own if least squares did not improve on it. The swarm and the simplex find
    the basin; Gauss–Newton steps find its bottom (on the documented chain the residual fell from
    4.8 mN to the true parameters' 1.4 mN)."""
    F0 = _simulate(space, [p0], t, xs, filt)[0]
    m0, _ = _profiled(F0, a, us, aa)
    cache = {}

    def friction(q):
        key = q.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = _simulate(space, [q], t, xs, filt)[0]
        return cache[key]

    def residual(Z):
        out = []
        for z in Z:
            F = friction(z[:-1])
            out.append(None if F is None else us - z[-1] * a - F)
        return out

    def jac(z):
        J, _ = _jacobian(space, z[:-1], t, xs, filt)
        return np.column_stack([-J, -a])

    lo = np.concatenate([space.lo, [1e-9]])
    hi = np.concatenate([space.hi, [np.inf]])
    z0 = np.clip(np.concatenate([p0, [max(m0, 1e-6)]]), lo, hi)
    sol = least_squares_fit(residual, z0, lo, hi, n=len(a), max_nfev=60, jac=jac)
    r0 = us - m0 * a - F0
    rms0 = rms_of(r0)
    F = friction(sol.x[:-1])
    if F is None:
        return p0, m0, r0, rms0
    m, r = _profiled(F, a, us, aa)
    rms = rms_of(r)
    return (sol.x[:-1], m, r, rms) if rms <= rms0 else (p0, m0, r0, rms0)


def _intervals(space, p, mass, r, t, xs, a, filt):
    """95% intervals of the physical parameters (see the module docs)."""
    dim = space.dim
    dF, steps = _jacobian(space, p, t, xs, filt)
    n = len(r)
    J = np.empty((n, dim + 1))
    J[:, :dim] = -dF  # r = u - m a - F: at a fixed mass, dr/dp = -dF/dp
    J[:, dim] = -a
    tau = max(1.0, _correlation_time(r))
    s2 = float(np.dot(r, r)) / max(n - dim - 1, 1)
    # columns equilibrated first, so that pinv drops directions the data do not see rather than
    # parameters with small units (an unexcited mass column is tiny, not absent); a column that is
    # exactly zero has an infinite variance
    norms = np.linalg.norm(J, axis=0)
    seen = norms > 0
    Js = J[:, seen] / norms[seen]
    cov = np.full((dim + 1, dim + 1), 0.0)
    inner = np.linalg.pinv(Js.T @ Js) / np.outer(norms[seen], norms[seen])
    cov[np.ix_(seen, seen)] = s2 * tau * inner
    cov[~seen, ~seen] = np.inf
    # delta method: the physical parameters as functions of (p, m)
    base = _physical(space, p, mass)
    G = np.empty((len(base), dim + 1))
    for j in range(dim):
        e = np.zeros(dim)
        e[j] = steps[j]
        G[:, j] = (_physical(space, p + e, mass) - _physical(space, p - e, mass)) / (2 * steps[j])
    G[:, dim] = 0.0
    G[-1, dim] = 1.0
    sd = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", G, cov, G), 0.0))
    names = parameter_names(space.n)
    intervals = {k: (float(v - 1.96 * s), float(v + 1.96 * s)) for k, v, s in zip(names, base, sd)}
    pinned = {k: bool(1.96 * s <= MASS_INTERVAL_LIMIT * abs(v)) for k, v, s in zip(names, base, sd)}
    return intervals, pinned, tau
