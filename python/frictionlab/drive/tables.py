"""An identified model in the forms drives accept: a friction table against velocity, a cogging table
over a period, and their readers (the table interpolated as the drive interpolates it).

**Velocity table** (:func:`velocity_table`): the model's steady friction against velocity,

    F_ss(v) = s(|v|) sgn v + σ₂ v + δ_σ |v| + F₀,

(the Stribeck curve s, the viscous level, the terms' asymmetry and offset; the position map is not a
function of velocity: the cogging table carries it), sampled at N breakpoints on each side of v = 0,
from |v| = 0 (the side's static level) to the largest speed asked for. The drive interpolates linearly
between a side's breakpoints and holds the last value beyond them. The breakpoints are placed to
minimise the largest deviation of that interpolation from the curve, on a grid fine near v = 0 (where
a Stribeck curve of shape < 1 has an infinite slope): for a tolerance ε, segments are grown greedily
from v = 0, each as long as its deviation stays within ε (a binary search of its end), and ε is
bisected to the least for which N − 1 segments reach the top speed. The values are the curve's own at
the knots (the table interpolates the curve).

**Cogging table** (:func:`cogging_table`): K values of the position map P(x) at x_j = j L / K over its
period L, read back by periodic linear interpolation; its error against the map is stated (the
largest and the RMS difference on a grid 16× finer). ``int8``: values as ``round(P / scale)`` in
[−127, 127] with the scale beside them (``scale`` given, or the map's largest |P| / 127); a given
scale that would clip the table is an error saying by how much.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .._errors import InputError
from ..models.terms import WithTerms

__all__ = ["VelocityTable", "CoggingTable", "steady_friction", "position_map", "velocity_table", "cogging_table",
           "interpolate_velocity_table", "interpolate_cogging_table", "dynamic_parts"]


def _split(model):
    return (model.model, model.terms) if isinstance(model, WithTerms) else (model, None)


def steady_friction(model, v) -> np.ndarray:
    """F_ss(v) of the module docs for a friction model (its terms' asymmetry and offset included, the
    map and the drift not)."""
    core, terms = _split(model)
    curve, viscous = core.steady_curve()
    v = np.asarray(v, dtype=float)
    f = np.asarray(curve(np.abs(v)), dtype=float) * np.sign(v) + viscous * v
    if terms is not None:
        f = f + terms.viscous_asymmetry_n_s_per_m * np.abs(v) + terms.offset_n
    return f


def position_map(model):
    """``(period, P)``: the model's position map, P a function of x, or None without one."""
    _, terms = _split(model)
    if terms is None or not (terms.map_cos_n or terms.map_table_n):
        return None
    return terms.map_period_m, terms.map_at


def dynamic_parts(model) -> Optional[str]:
    """What a table of a dynamic model drops (None for the static model)."""
    core, _ = _split(model)
    kind = core.kind
    return {"static": None,
            "gms": "presliding (the blocks' springs) and the frictional lag (the slip memory, rate C)",
            "lugre": "presliding (the bristles' stiffness σ₀ and damping σ₁) and the frictional lag",
            "elasto-plastic": "presliding (σ₀, σ₁) and the elastic stick below the breakaway deflection",
            "dahl": "presliding (σ₀): the smooth rise of friction after every reversal",
            "maxwell-slip": "presliding (the elements' springs) and the hysteresis of the reversals"}.get(
        kind, f"the {kind} model's internal state")


@dataclass(frozen=True)
class VelocityTable:
    """Breakpoints of each side: ``velocity`` (signed; the negative side's first row is at −0) and
    ``friction``, the side of each row (``direction``, +1 or −1), and the largest deviation of the
    drive's interpolation from the model's curve over the range (``max_deviation``, where it is:
    ``at_velocity``)."""

    direction: np.ndarray
    velocity: np.ndarray
    friction: np.ndarray
    max_deviation: float
    at_velocity: float


def _interp_error(f, knots, grid):
    return np.abs(np.interp(grid, knots, f(knots)) - f(grid))


def _minimax_knots(f, vmax: float, n: int, grid: np.ndarray) -> np.ndarray:
    """``n`` knots on [0, vmax] (both ends included) for the minimax linear interpolation of f through
    its own values at the knots: the least tolerance ε (bisection) for which segments grown greedily
    from 0, each as long as its largest deviation stays within ε, reach vmax in n − 1 of them."""
    y = f(grid)

    def seg_error(i, j):
        xs, ys = grid[i:j + 1], y[i:j + 1]
        line = ys[0] + (ys[-1] - ys[0]) * (xs - xs[0]) / (xs[-1] - xs[0])
        return float(np.max(np.abs(line - ys)))

    def knots_for(eps):
        idx, i = [0], 0
        while i < len(grid) - 1 and len(idx) <= n:
            lo, hi = i + 1, len(grid) - 1
            if seg_error(i, hi) <= eps:
                lo = hi
            else:
                while hi - lo > 1:  # the farthest end within eps (the error grows with the segment)
                    mid = (lo + hi) // 2
                    if seg_error(i, mid) <= eps:
                        lo = mid
                    else:
                        hi = mid
            i = lo
            idx.append(i)
        return idx

    lo_eps, hi_eps = 0.0, float(np.ptp(y)) + 1e-300
    best = knots_for(hi_eps)
    for _ in range(60):
        mid = 0.5 * (lo_eps + hi_eps)
        idx = knots_for(mid)
        if idx[-1] == len(grid) - 1 and len(idx) <= n:
            hi_eps, best = mid, idx
        else:
            lo_eps = mid
    knots = grid[best]
    if len(knots) < n:  # reached with fewer: split the longest segments (never worse)
        knots = np.array(knots, dtype=float)
        while len(knots) < n:
            j = int(np.argmax(np.diff(knots)))
            knots = np.insert(knots, j + 1, 0.5 * (knots[j] + knots[j + 1]))
    return np.asarray(knots, dtype=float)


def velocity_table(model, points: int, max_velocity: float) -> VelocityTable:
    """The velocity table of the module docs, ``points`` breakpoints a side up to ``max_velocity``."""
    if not (isinstance(points, int) and not isinstance(points, bool) and points >= 2):
        raise InputError(f"invalid points = {points!r}: a whole number >= 2 (breakpoints on each side)")
    vmax = float(max_velocity)
    if not (math.isfinite(vmax) and vmax > 0):
        raise InputError(f"invalid max_velocity = {max_velocity!r}: it must be finite and > 0")
    # a grid fine near 0, where a Stribeck curve bends, and even beyond
    grid = np.unique(np.concatenate([np.geomspace(vmax * 1e-7, vmax, 6000), np.linspace(0, vmax, 4001)]))
    rows, worst, at = [], -1.0, 0.0
    for side in (-1.0, 1.0):
        def f(s, side=side):
            s = np.asarray(s, dtype=float)
            out = steady_friction(model, side * np.maximum(s, 1e-300))
            return np.where(s == 0, steady_friction(model, side * 1e-300), out)

        knots = _minimax_knots(f, vmax, points, grid)
        e = _interp_error(f, knots, grid)
        if e.max() > worst:
            worst, at = float(e.max()), float(side * grid[int(np.argmax(e))])
        values = f(knots)
        order = slice(None, None, -1) if side < 0 else slice(None)
        rows += [(side, side * k if k else (-0.0 if side < 0 else 0.0), fv) for k, fv in
                 zip(knots[order], values[order])]
    d, v, F = (np.array(c) for c in zip(*rows))
    return VelocityTable(direction=d, velocity=v, friction=F, max_deviation=worst, at_velocity=at)


def interpolate_velocity_table(direction, velocity, friction, v) -> np.ndarray:
    """The friction a drive reads off a velocity table at ``v``: linear between the breakpoints of the
    side of v's sign (v = 0 on the positive side), the end value held beyond the last one."""
    direction, velocity, friction = (np.asarray(c, dtype=float) for c in (direction, velocity, friction))
    v = np.asarray(v, dtype=float)
    out = np.empty_like(v)
    for side in (-1.0, 1.0):
        rows = direction == side
        s = np.abs(velocity[rows])
        order = np.argsort(s)
        sel = (v < 0) if side < 0 else (v >= 0)
        out[sel] = np.interp(np.abs(v[sel]), s[order], friction[rows][order])
    return out


@dataclass(frozen=True)
class CoggingTable:
    """``values`` at ``x_j = j period / K`` (in the model's force unit, or int8 with ``scale``: the force
    is ``scale · value``), the error of the periodic interpolation against the map (``max_error``,
    ``rms_error``) and, for int8, its rounding included."""

    period: float
    values: np.ndarray
    scale: Optional[float]
    max_error: float
    rms_error: float
    amplitude: float


def cogging_table(model, points: int, *, int8: bool = False, scale: Optional[float] = None) -> CoggingTable:
    """The cogging table of the module docs: ``points`` (K ≥ 3) values of the model's position map."""
    pm = position_map(model)
    if pm is None:
        raise InputError("invalid model: it has no position map to tabulate (identify it with the position-map "
                         "term, --terms ...,position-map)")
    if not (isinstance(points, int) and not isinstance(points, bool) and points >= 3):
        raise InputError(f"invalid points = {points!r}: a cogging table needs K >= 3 points")
    L, P = pm
    x = np.arange(points) * L / points
    values = P(x)
    amp = float(np.max(np.abs(values))) if points else 0.0
    s = None
    if int8 or scale is not None:
        s = float(scale) if scale is not None else (amp / 127.0 if amp > 0 else 1.0)
        if not (math.isfinite(s) and s > 0):
            raise InputError(f"invalid int8 scale = {scale!r}: it must be finite and > 0")
        if amp / s > 127.0 + 1e-9:
            raise InputError(f"invalid int8 scale = {s!r}: the table's largest |value| {amp:.6g} is {amp / s:.1f} "
                             f"steps, beyond int8's 127: it would clip by {amp - 127.0 * s:.6g} "
                             f"({100 * (amp / (127.0 * s) - 1):.1f}% of the clipped level); a scale >= "
                             f"{amp / 127.0:.6g} fits")
        values = np.rint(values / s).astype(np.int8)
    fine = np.arange(16 * points) * L / (16 * points)
    back = interpolate_cogging_table(L, values, fine, scale=s)
    err = back - P(fine)
    return CoggingTable(period=L, values=values, scale=s, max_error=float(np.max(np.abs(err))),
                        rms_error=float(np.sqrt(np.mean(err ** 2))), amplitude=amp)


def interpolate_cogging_table(period: float, values, x, *, scale: Optional[float] = None) -> np.ndarray:
    """A cogging table read at positions ``x``: periodic linear interpolation of its K values (times
    ``scale`` for an integer table)."""
    v = np.asarray(values, dtype=float) * (1.0 if scale is None else float(scale))
    K = len(v)
    u = np.mod(np.asarray(x, dtype=float), period) / period * K
    i = np.floor(u).astype(int) % K
    w = u - np.floor(u)
    return (1 - w) * v[i] + w * v[(i + 1) % K]
