"""The identification engine: every method's models run in one batch, one finite-difference Jacobian,
one least-squares driver and one global search.

* :func:`run_models`: the friction of each candidate model under one motion, in one parallel batch
  (the core's ``simulate_motion_batch``; a thread per core where a sub-step rate is asked for), None
  where a candidate is not a valid model or its force is not finite;
* :func:`fd_jacobian`: central differences of a batch function (points -> vectors), every probe in
  one call, so in one parallel batch; a column is 0 where a probe left the valid models;
* :func:`least_squares_fit`: bounded trust-region least squares (scipy's ``least_squares``, ``trf``,
  ``x_scale="jac"``) on a batch residual, its Jacobian by :func:`fd_jacobian` unless given;
* :func:`search`: a seeded particle swarm (written here: scipy has none, and the PSO packages on PyPI
  are not maintained; vectorised over the swarm with the parallel batch) and Nelder–Mead polishes (scipy).
"""
from __future__ import annotations

import os
from typing import Callable, List, Optional, Sequence

import numpy as np

from .._core import simulate_motion, simulate_motion_batch

__all__ = ["run_models", "fd_jacobian", "least_squares_fit", "search", "rms_costs"]

#: A batch function: a list of points -> a list of vectors (None where a point is not valid).
Batch = Callable[[Sequence[np.ndarray]], List[Optional[np.ndarray]]]


class Runs(list):
    """:func:`run_models`' outputs, and ``ran``: how many models it ran (the points ``make`` accepted)."""

    ran: int = 0


def run_models(make, points, t, x, *, rate_step: Optional[float] = None) -> Runs:
    """The friction of ``make(p)`` (a friction model) for each point, driven by ``x`` at ``t`` (linear
    between samples, solved exactly), in one parallel batch; None where ``make`` refuses the point
    (a ``ValueError``, so every named input error) or the run fails or leaves the finite numbers.
    ``rate_step``: the elasto-plastic blend's sub-step (its rate times the step) for a search's
    cheaper runs, each run then on a thread of its own (the binding releases the GIL)."""
    handles, ok = [], []
    for p in points:
        try:
            handles.append(make(p)._handle)
            ok.append(True)
        except ValueError:
            ok.append(False)
    if rate_step is not None:
        sims = _threaded(handles, t, x, rate_step)
    elif len(handles) > 1:
        sims = simulate_motion_batch(handles, t, x)
    else:
        sims = [simulate_motion(h, t, x)["friction"] for h in handles]
    it = iter(sims)
    out = Runs()
    out.ran = len(handles)
    for good in ok:
        F = np.asarray(next(it)) if good else None
        out.append(F if F is not None and np.all(np.isfinite(F)) else None)
    return out


def _threaded(handles, t, x, rate_step):
    from concurrent.futures import ThreadPoolExecutor

    def one(h):
        try:
            return np.asarray(simulate_motion(h, t, x, max_rate_times_step=rate_step)["friction"])
        except (ValueError, RuntimeError):
            return np.full(len(t), np.nan)

    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        return list(pool.map(one, handles))


def rms_costs(outputs, target) -> np.ndarray:
    """The RMS of ``output − target`` for each output of a batch (inf where None or not finite)."""
    out = np.full(len(outputs), np.inf)
    for i, F in enumerate(outputs):
        if F is not None:
            e = float(np.sqrt(np.mean((F - target) ** 2)))
            out[i] = e if np.isfinite(e) else np.inf
    return out


def fd_jacobian(batch: Batch, p, n: int):
    """d batch(p)/dp by central differences, steps ``1e-4 max(1, |p_j|)``, every probe in one call of
    ``batch``; a column is 0 where a probe was not valid. Returns (J, steps)."""
    p = np.asarray(p, dtype=float)
    dim = len(p)
    steps = 1e-4 * np.maximum(1.0, np.abs(p))
    eye = np.eye(dim)
    sims = batch([p + sgn * steps[j] * eye[j] for j in range(dim) for sgn in (1.0, -1.0)])
    cols = []
    for j in range(dim):
        fp, fm = sims[2 * j], sims[2 * j + 1]
        cols.append(np.zeros(n) if fp is None or fm is None else (fp - fm) / (2 * steps[j]))
    return np.column_stack(cols) if cols else np.zeros((n, 0)), steps


def least_squares_fit(residual: Batch, p0, lo, hi, *, n: int, max_nfev: int, invalid: float = 1e3, jac=None):
    """Bounded trust-region least squares (scipy) on ``residual`` (a batch function: points -> their
    residual vectors of length ``n``, None where invalid, which counts as a residual of ``invalid``
    everywhere) from ``p0`` (clipped into the box), the Jacobian by :func:`fd_jacobian` unless ``jac``.
    Returns scipy's solution (``x``, ``fun``, ``nfev``)."""
    from scipy.optimize import least_squares

    def fun(p):
        r = residual([p])[0]
        return np.full(n, invalid) if r is None else r

    if jac is None:
        def jac(p):
            return fd_jacobian(residual, p, n)[0]

    return least_squares(fun, np.clip(p0, lo, hi), jac=jac, bounds=(lo, hi), method="trf", x_scale="jac",
                         max_nfev=max_nfev)


def search(lo, hi, cost_batch, guess, *, method: str, seed: int, swarm: int, iterations: int, progress: bool,
           maxfev: int = 3000, starts_from_swarm: int = 3, with_candidates: bool = False):
    """Minimise ``cost_batch`` (a list of points -> their costs, evaluated together) over the box
    ``[lo, hi]``: PSO from ``guess`` and a seeded swarm, then Nelder-Mead from the three best; or
    Nelder-Mead alone from ``guess`` and three seeded random points. Returns (best point, its cost,
    evaluations), and with ``with_candidates`` every polished point with its cost, best first."""
    from scipy.optimize import minimize

    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    dim = len(lo)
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

    if method == "pso":
        # global-best PSO with the constriction coefficients of Clerc & Kennedy (2002)
        w, c1, c2 = 0.7298, 1.49618, 1.49618
        P = lo + rng.random((swarm, dim)) * (hi - lo)
        P[0] = guess
        V = (rng.random((swarm, dim)) - 0.5) * (hi - lo) * 0.2
        cost = cost_batch(P)
        evals += swarm
        best_p, best_c = P.copy(), cost.copy()
        g = int(np.argmin(best_c))
        for _ in range(iterations):
            r1, r2 = rng.random((2, swarm, dim))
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
        starts = [guess] + [lo + rng.random(dim) * (hi - lo) for _ in range(3)]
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
