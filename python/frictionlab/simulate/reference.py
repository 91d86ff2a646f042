"""Independent, slow implementations of the GMS plant, for cross-checking and benchmarks.

They share no code with the Rust core (only the model's equations), so agreement between
them is evidence that both are right:

* :func:`solve_ivp_zoh`: ``scipy.integrate.solve_ivp`` with terminal switching events and
  restarts, as a careful user would write it; accurate to its tolerances.
* :func:`python_rk4_zoh`: a plain fixed-step RK4 loop that checks modes at step ends, as a
  quick script would; first order across switches.
"""
from __future__ import annotations

import math
from typing import List, Tuple

import numpy as np
from scipy.integrate import solve_ivp

from ..models.friction import ExponentialStribeck, Plant

__all__ = ["solve_ivp_zoh", "python_rk4_zoh", "solve_ivp_pd", "python_rk4_pd"]

_TOL = 1e-12  # relative breakaway tolerance, the core's BREAKAWAY_TOLERANCE


class _Model:
    def __init__(self, plant: Plant):
        f = plant.friction
        if not isinstance(f.stribeck, ExponentialStribeck) or f.slip_law != "paper" or f.viscous_n_s_per_m != 0.0:
            raise NotImplementedError("the reference implements eq. (4) with the exponential curve (5) only")
        s = f.stribeck
        self.m = plant.mass_kg
        self.k = np.asarray(f.stiffness_n_per_m)
        self.a = np.asarray(f.alpha)
        self.c = f.c_n_per_s
        self.fc, self.fs, self.vs, self.sig = s.coulomb_n, s.static_n, s.stribeck_velocity_m_per_s, s.shape
        self.n = len(self.k)

    def s(self, v: float) -> float:
        return self.fc + (self.fs - self.fc) * math.exp(-((abs(v) / self.vs) ** self.sig))

    def rhs(self, modes: List[int], u: float, y) -> np.ndarray:
        # modes[i]: 0 sticking, +1/-1 slipping in that direction
        v = y[1]
        dy = np.empty(2 + self.n)
        dy[0] = v
        dy[1] = (u - float(np.sum(y[2:]))) / self.m
        s = None
        for i, d in enumerate(modes):
            if d == 0:
                dy[2 + i] = self.k[i] * v
            else:
                s = self.s(v) if s is None else s
                dy[2 + i] = self.c * (self.a[i] * d - y[2 + i] / s)
        return dy

    def settle(self, modes: List[int], y) -> List[int]:
        v = y[1]
        out = list(modes)
        for i in range(self.n):
            if out[i] != 0 and out[i] * v <= 0.0:
                out[i] = 0
            if out[i] == 0 and v != 0.0 and self.a[i] * self.s(v) * (1 + _TOL) - abs(y[2 + i]) < 0.0:
                out[i] = 1 if v > 0 else -1
        return out


def _events(m: _Model, modes: List[int]):
    """One terminal event per block: velocity through zero (slipping), breakaway margin (sticking)."""
    events = []
    for i, d in enumerate(modes):
        if d != 0:
            ev = (lambda tt, yy, d=d: d * yy[1])
        else:
            ev = (lambda tt, yy, i=i: m.a[i] * m.s(yy[1]) * (1 + _TOL) - abs(yy[2 + i]))
        ev.terminal = True
        ev.direction = -1
        events.append(ev)
    return events


def _integrate_segment(m: _Model, modes: List[int], y, t0: float, t1: float, force, **kw):
    """solve_ivp from t0 towards t1 until the first switch; returns (y, t, modes, nfev)."""
    sol = solve_ivp(lambda tt, yy: m.rhs(modes, force(yy), yy), (t0, t1), y, events=_events(m, modes), **kw)
    hit = [(te[0], j) for j, te in enumerate(sol.t_events) if len(te)]
    if not hit:
        return sol.y[:, -1].copy(), t1, modes, sol.nfev
    te, j = min(hit)
    y = sol.y_events[j][0].copy()
    new = m.settle(modes, y)
    if new == modes:
        # the event point sits on the boundary: force the switch it reports
        new[j] = 0 if modes[j] != 0 else (1 if y[1] > 0 else -1)
    return y, float(te), new, sol.nfev


def solve_ivp_zoh(plant: Plant, t, u, *, rtol: float = 1e-12, atol: float = 1e-16,
                  method: str = "DOP853") -> Tuple[np.ndarray, np.ndarray]:
    """x and v at each ``t[k]`` under the held force ``u[k]``, by solve_ivp with located switches."""
    m = _Model(plant)
    t = np.asarray(t, float)
    u = np.asarray(u, float)
    y = np.zeros(2 + m.n)
    modes = [0] * m.n
    xs, vs = [0.0], [0.0]
    for k in range(len(t) - 1):
        t0, t1, uk = float(t[k]), float(t[k + 1]), float(u[k])
        while t0 < t1:
            modes = m.settle(modes, y)
            y, t0, modes, _ = _integrate_segment(m, modes, y, t0, t1, lambda yy, uk=uk: uk, method=method,
                                                 rtol=rtol, atol=atol)
        xs.append(y[0])
        vs.append(y[1])
    return np.asarray(xs), np.asarray(vs)


def python_rk4_zoh(plant: Plant, t, u, *, dt: float) -> Tuple[np.ndarray, np.ndarray]:
    """x and v at each ``t[k]``: fixed-step RK4 in pure Python, modes checked at step ends."""
    m = _Model(plant)
    t = np.asarray(t, float)
    u = np.asarray(u, float)
    y = [0.0] * (2 + m.n)
    modes = [0] * m.n
    k_, a_, c, n, mass = list(m.k), list(m.a), m.c, m.n, m.m
    fc, fs, vs_, sig = m.fc, m.fs, m.vs, m.sig

    def f(yy, uk):
        v = yy[1]
        out = [v, (uk - sum(yy[2:])) / mass]
        s = fc + (fs - fc) * math.exp(-((abs(v) / vs_) ** sig))
        for i in range(n):
            out.append(k_[i] * v if modes[i] == 0 else c * (a_[i] * modes[i] - yy[2 + i] / s))
        return out

    xs, vs = [0.0], [0.0]
    for k in range(len(t) - 1):
        steps = max(1, int(math.ceil((t[k + 1] - t[k]) / dt * (1 - 1e-9))))
        h = (t[k + 1] - t[k]) / steps
        uk = float(u[k])
        for _ in range(steps):
            k1 = f(y, uk)
            k2 = f([a + 0.5 * h * b for a, b in zip(y, k1)], uk)
            k3 = f([a + 0.5 * h * b for a, b in zip(y, k2)], uk)
            k4 = f([a + h * b for a, b in zip(y, k3)], uk)
            y = [a + h / 6 * (p + 2 * q + 2 * r + s) for a, p, q, r, s in zip(y, k1, k2, k3, k4)]
            modes = m.settle(modes, y)
        xs.append(y[0])
        vs.append(y[1])
    return np.asarray(xs), np.asarray(vs)


def solve_ivp_pd(plant: Plant, kp: float, kd: float, x_ref: float, t_end: float, *, rtol: float = 1e-6,
                 atol: float = 1e-9, method: str = "RK45", max_step: float = np.inf) -> Tuple[float, int]:
    """x(t_end) under continuous PD ``u = kp (x_ref - x) - kd v``, by solve_ivp with terminal switching
    events and restarts. Returns (x_end, number of right-hand-side evaluations)."""
    m = _Model(plant)
    y = np.zeros(2 + m.n)
    modes = [0] * m.n
    t0, nfev = 0.0, 0
    while t0 < t_end:
        modes = m.settle(modes, y)
        y, t0, modes, n = _integrate_segment(m, modes, y, t0, t_end, lambda yy: kp * (x_ref - yy[0]) - kd * yy[1],
                                             method=method, rtol=rtol, atol=atol, max_step=max_step)
        nfev += n
    return float(y[0]), nfev


def python_rk4_pd(plant: Plant, kp: float, kd: float, x_ref: float, t_end: float, *, dt: float) -> Tuple[float, int]:
    """x(t_end) under continuous PD by a plain fixed-step RK4 loop, modes checked at step ends."""
    m = _Model(plant)
    y = [0.0] * (2 + m.n)
    modes = [0] * m.n
    k_, a_, c, n, mass = list(m.k), list(m.a), m.c, m.n, m.m
    fc, fs, vs_, sig = m.fc, m.fs, m.vs, m.sig

    def f(yy):
        v = yy[1]
        u = kp * (x_ref - yy[0]) - kd * v
        out = [v, (u - sum(yy[2:])) / mass]
        s = fc + (fs - fc) * math.exp(-((abs(v) / vs_) ** sig))
        for i in range(n):
            out.append(k_[i] * v if modes[i] == 0 else c * (a_[i] * modes[i] - yy[2 + i] / s))
        return out

    steps = int(round(t_end / dt))
    for _ in range(steps):
        k1 = f(y)
        k2 = f([p + 0.5 * dt * q for p, q in zip(y, k1)])
        k3 = f([p + 0.5 * dt * q for p, q in zip(y, k2)])
        k4 = f([p + dt * q for p, q in zip(y, k3)])
        y = [p + dt / 6 * (a + 2 * b + 2 * cc + d) for p, a, b, cc, d in zip(y, k1, k2, k3, k4)]
        modes = m.settle(modes, y)
    return y[0], steps
