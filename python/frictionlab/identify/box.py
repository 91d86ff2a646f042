"""The box a model's identification searches in: its class's search space (:mod:`.spaces`) without
the viscous coordinate (fitted linearly), with bounds from what the record can show, the user's
bounds over them, and the parameters held at a value instead of searched.

Bounds from the record (docs/identification.md, "Bounds from the record"), every one a time constant
or a length the record cannot resolve beyond:

* GMS's slip time constant s(v)/C: between one sample period and the longest memory the record can
  tell from the levels and the offset, a tenth of the record and half the shortest interval between
  two reversals of the motion (a memory that outlasts it never settles between them);
* every presliding stiffness (LuGre's and the elasto-plastic model's σ₀, Dahl's σ₀, each GMS block's
  and each Maxwell-slip element's k): at most the force scale over the record's position resolution
  (its smallest nonzero step): a presliding displacement F/k shorter than one step of the encoder is
  invisible, which is also the bristle dynamics' time constant ℓ/|v| bounded by a step's time;
* LuGre's (and the elasto-plastic model's) micro-damping σ₁: the presliding damping time σ₁/σ₀ at most
  half the shortest interval between reversals (a tenth of the record without two), with σ₀ at its
  ceiling.

Each only ever tightens the class's own box. A user's bound (``bounds``) replaces the box of its
parameter; a held parameter (``hold``) is not searched: at a value, or at the ``"floor"`` or the
``"ceiling"`` of its box (what a flagged model's reduction uses, :func:`.validate.reduction`).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from .._errors import InputError
from .protocol import Protocol
from .spaces import coordinate_names, physical_name

__all__ = ["SearchBox", "shortest_reversal", "resolution", "HOLD_WORDS"]

#: Hold values that name a side of the box instead of a number.
HOLD_WORDS = ("floor", "ceiling")


def fixed_viscous(space, probe):
    """Indices of the space's coordinates that move only the model's viscous term (fitted linearly here)."""
    base = space.model(probe)
    out = []
    for i in range(space.dim):
        q = probe.copy()
        q[i] += 0.5
        try:
            m = space.model(q)
        except (ValueError, InputError):
            continue
        if m.viscous_n_s_per_m != base.viscous_n_s_per_m and dataclasses.replace(m, viscous_n_s_per_m=0.0) == \
                dataclasses.replace(base, viscous_n_s_per_m=0.0):
            out.append(i)
    return out


def shortest_reversal(protos: Sequence[Protocol]) -> Optional[float]:
    """The shortest interval [s] between two reversals of the motion (the filtered velocity's sign,
    ignoring speeds below 1% of the records' largest), over every record; None without two reversals
    in any record."""
    best = None
    top = max(float(np.max(np.abs(q.v))) for q in protos)
    for q in protos:
        v = np.asarray(q.v)
        s = np.sign(v) * (np.abs(v) > 0.01 * top)
        moving = np.flatnonzero(s != 0)
        if moving.size < 2:
            continue
        flips = moving[1:][np.diff(s[moving]) != 0]
        if flips.size >= 2:
            d = float(np.min(np.diff(q.t[flips])))
            best = d if best is None else min(best, d)
    return best


def resolution(records) -> Optional[float]:
    """The records' position resolution: the smallest nonzero step of their raw positions (an encoder's
    count), None if no record moves."""
    out = None
    for r in records:
        dx = np.abs(np.diff(np.asarray(r.x, dtype=float)))
        dx = dx[dx > 0]
        if dx.size:
            out = float(dx.min()) if out is None else min(out, float(dx.min()))
    return out


class SearchBox:
    """A model class's search space without its viscous coordinate(s), bounded from the record (the
    module docs): ``lo``, ``hi``, ``guesses`` over the free coordinates, ``full(q)`` the space's
    coordinates, ``model(q)`` the model (its viscous term zero), ``held`` what is held."""

    def __init__(self, space, kind: str, p: Protocol, record_s: float, reversal_s: Optional[float] = None,
                 bounds: Optional[Dict[str, Tuple[float, float]]] = None, elements: int = 1,
                 hold: Optional[Dict[str, object]] = None, resolution_m: Optional[float] = None,
                 force_n: Optional[float] = None):
        self.space = space
        g0 = space.guesses[0]
        self.fixed = fixed_viscous(space, g0)
        self.base = g0.copy()
        self.base[self.fixed] = space.lo[self.fixed]
        names = coordinate_names(kind, elements)
        by_physical = {physical_name(c): i for i, c in enumerate(names) if physical_name(c)}
        lo, hi = space.lo.copy(), space.hi.copy()
        longest = 0.1 * record_s if reversal_s is None else min(0.1 * record_s, 0.5 * reversal_s)
        if kind == "gms":
            # log C: the slip time constant s(v)/C between a sample period and the longest memory;
            # s(v) between the curve's lowest and highest guesses of the level
            n = space.n
            fc = min(math.exp(g[2 * n]) for g in space.guesses)
            fs = max(math.exp(g[2 * n]) + math.exp(g[2 * n + 1]) for g in space.guesses)
            hi[2 * n - 1] = math.log(fc / p.period_s)
            lo[2 * n - 1] = min(math.log(fs / max(longest, 2 * p.period_s)), hi[2 * n - 1] - math.log(2.0))
        if resolution_m and force_n:
            stiff = [i for i, c in enumerate(names) if c == "log sigma0" or c.startswith("log k_")]
            for i in stiff:
                hi[i] = max(min(hi[i], math.log(force_n / resolution_m)), lo[i] + math.log(2.0))
            if "log sigma1" in names:
                i, j = names.index("log sigma1"), names.index("log sigma0")
                hi[i] = max(min(hi[i], hi[j] + math.log(longest)), lo[i] + math.log(2.0))
        for name, pair in (bounds or {}).items():
            if name not in by_physical:
                raise InputError(f"invalid bound {name!r}: the {kind} model's bounded parameters are "
                                 f"{', '.join(by_physical)}")
            try:
                b_lo, b_hi = (float(v) for v in pair)
            except (TypeError, ValueError):
                raise InputError(f"invalid bound {name} = {pair!r}: expected (low, high)") from None
            if not (math.isfinite(b_lo) and math.isfinite(b_hi) and 0 < b_lo < b_hi):
                raise InputError(f"invalid bound {name} = ({b_lo!r}, {b_hi!r}): it must satisfy 0 < low < high "
                                 f"(the parameter is positive)")
            i = by_physical[name]
            lo[i], hi[i] = math.log(b_lo), math.log(b_hi)
        self.held: Dict[str, object] = {}
        for name, value in (hold or {}).items():
            if name not in by_physical or by_physical[name] in self.fixed:
                raise InputError(f"invalid hold {name!r}: the {kind} model's parameters that can be held are "
                                 f"{', '.join(k for k, i in by_physical.items() if i not in self.fixed)}")
            i = by_physical[name]
            if value in HOLD_WORDS:
                self.base[i] = lo[i] if value == "floor" else hi[i]
            else:
                try:
                    v = float(value)
                except (TypeError, ValueError):
                    raise InputError(f"invalid hold {name} = {value!r}: expected a number, floor or ceiling") from None
                if not (math.isfinite(v) and v > 0):
                    raise InputError(f"invalid hold {name} = {value!r}: it must be finite and > 0 (the parameter "
                                     f"is positive)")
                self.base[i] = math.log(v)
            self.held[name] = value
        held_i = {by_physical[k] for k in self.held}
        self.free = [i for i in range(space.dim) if i not in self.fixed and i not in held_i]
        self.lo, self.hi = lo[self.free], hi[self.free]
        self.dim = len(self.free)
        self.guesses = [np.clip(np.asarray(g, float)[self.free], self.lo, self.hi) for g in space.guesses]

    def full(self, q):
        p = self.base.copy()
        p[self.free] = q
        return p

    def model(self, q):
        return dataclasses.replace(self.space.model(self.full(q)), viscous_n_s_per_m=0.0)
