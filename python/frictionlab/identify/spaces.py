"""Every model's identification search space, keyed by the model's kind (:data:`SEARCH_SPACES`).

A space is the model's parameters in unconstrained coordinates (logarithms of the positive ones,
softmax logits for GMS's fractions α (Σα = 1 exactly), F_S = F_C + exp(p), a logistic for the
elasto-plastic z_ba fraction), so every candidate is a valid model; bounds are boxes in those
coordinates derived from the data's scales (:func:`read_off`), and the starting points are read off
the data too. The models do not know how they are identified; a new model's space is its line here.
"""
from __future__ import annotations

import math
from typing import List

import numpy as np

from .._errors import InputError
from ..models.terms import WithTerms
from ..models.friction import GMS, Dahl, ElastoPlastic, ExponentialStribeck, LuGre, MaxwellSlip, StaticFriction

__all__ = ["SEARCH_SPACES", "search_space", "GmsSpace", "read_off", "initial_guess", "gms_space", "nested_start"]


class GmsSpace:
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


def read_off(t, x, f) -> dict:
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


def initial_guess(space: GmsSpace, t, x, f) -> np.ndarray:
    """A starting point read off the data (:func:`read_off`): the Stribeck curve's levels, the total
    presliding stiffness split 2:1 from the first block to the last, equal fractions, and C from a
    20 ms lag."""
    n = space.n
    d = read_off(t, x, f)
    curve = ExponentialStribeck(coulomb_n=d["coulomb_n"], static_n=d["static_n"],
                                stribeck_velocity_m_per_s=d["stribeck_velocity_m_per_s"], shape=1.0)
    w = np.linspace(2.0, 1.0, n)
    k = d["stiffness_n_per_m"] * w / w.sum()
    p = np.concatenate([np.log(k), np.zeros(n - 1),
                        [math.log(curve.static_n / 0.02), math.log(curve.coulomb_n),
                         math.log(max(curve.static_n - curve.coulomb_n, 1e-3 * curve.static_n)),
                         math.log(curve.stribeck_velocity_m_per_s), math.log(curve.shape)]])
    return np.clip(p, space.lo, space.hi)


class _Box:
    """Bounds and a guess in a model's search coordinates; ``model(p)`` builds the model."""

    def __init__(self, lo, hi, guesses):
        self.lo, self.hi = np.asarray(lo, float), np.asarray(hi, float)
        self.dim = len(self.lo)
        self.guesses = [np.clip(np.asarray(g, float), self.lo, self.hi) for g in guesses]


def _curve(lfc, ldf, lvs, lsig) -> ExponentialStribeck:
    fc = math.exp(lfc)
    return ExponentialStribeck(coulomb_n=fc, static_n=fc + math.exp(ldf), stribeck_velocity_m_per_s=math.exp(lvs),
                               shape=math.exp(lsig))


def _curve_box(d):
    """Bounds and a guess for (log F_C, log(F_S - F_C), log V_S, log shape)."""
    fmax, vmax = d["force_n"], d["speed_m_per_s"]
    lo = [math.log(fmax * 1e-3), math.log(fmax * 1e-3), math.log(vmax * 1e-3), math.log(0.2)]
    hi = [math.log(fmax * 2.0), math.log(fmax * 2.0), math.log(vmax * 2.0), math.log(5.0)]
    fc, fs = d["coulomb_n"], d["static_n"]
    guess = [math.log(fc), math.log(max(fs - fc, 1e-3 * fs)), math.log(d["stribeck_velocity_m_per_s"]), 0.0]
    return lo, hi, guess


class _BristleSpace(_Box):
    """LuGre (``kind = "lugre"``) or the elasto-plastic model: log σ0, log σ1, log σ2, the curve's four,
    and for the elasto-plastic model q with z_ba = 0.999 F_C/σ0 / (1 + e^-q)."""

    def __init__(self, kind: str, d):
        self.kind = kind
        fmax, vmax, travel = d["force_n"], d["speed_m_per_s"], max(d["travel_m"], 1e-9)
        damp = fmax / vmax  # a damping scale [N s/m]
        clo, chi, cg = _curve_box(d)
        lo = [math.log(fmax / travel * 0.1), math.log(damp * 1e-6), math.log(damp * 1e-6)] + clo
        hi = [math.log(fmax / 1e-9), math.log(damp * 1e4), math.log(damp * 10)] + chi
        k = math.log(d["stiffness_n_per_m"])
        guesses = [[k, math.log(damp * s1), math.log(damp * 1e-3)] + cg for s1 in (1e-3, 1e-1, 10.0)]
        if kind == "elasto-plastic":
            lo, hi, guesses = lo + [-6.0], hi + [6.0], [g + [0.0] for g in guesses]
        super().__init__(lo, hi, guesses)

    def model(self, p):
        s0, s1, s2 = (math.exp(v) for v in p[:3])
        curve = _curve(*p[3:7])
        if self.kind == "lugre":
            return LuGre(sigma0_n_per_m=s0, sigma1_n_s_per_m=s1, viscous_n_s_per_m=s2, stribeck=curve)
        zba = 0.999 * curve.coulomb_n / s0 / (1.0 + math.exp(-p[7]))
        return ElastoPlastic(sigma0_n_per_m=s0, sigma1_n_s_per_m=s1, viscous_n_s_per_m=s2,
                             breakaway_deflection_m=zba, stribeck=curve)


class _DahlSpace(_Box):
    """log σ0, log F_C."""

    def __init__(self, d):
        fmax, travel = d["force_n"], max(d["travel_m"], 1e-9)
        super().__init__([math.log(fmax / travel * 0.1), math.log(fmax * 1e-3)],
                         [math.log(fmax / 1e-9), math.log(fmax * 2.0)],
                         [[math.log(d["stiffness_n_per_m"]), math.log(d["coulomb_n"])]])

    def model(self, p):
        return Dahl(sigma0_n_per_m=math.exp(p[0]), coulomb_n=math.exp(p[1]))


class _MaxwellSlipSpace(_Box):
    """log k_i and log W_i of N elements."""

    def __init__(self, n: int, d):
        self.n = n
        fmax, travel = d["force_n"], max(d["travel_m"], 1e-9)
        w = np.linspace(2.0, 1.0, n)
        k = d["stiffness_n_per_m"] * w / w.sum()
        # thresholds spread so that the elements break away one after another
        thresholds = d["coulomb_n"] * np.linspace(0.5, 1.5, n) / np.linspace(0.5, 1.5, n).sum()
        super().__init__([math.log(fmax / travel * 0.01)] * n + [math.log(fmax * 1e-4)] * n,
                         [math.log(fmax / 1e-9)] * n + [math.log(fmax * 2.0)] * n,
                         [np.concatenate([np.log(k), np.log(thresholds)])])

    def model(self, p):
        n = self.n
        return MaxwellSlip(stiffness_n_per_m=np.exp(p[:n]), thresholds_n=np.exp(p[n:]))


class _StaticSpace(_Box):
    """The curve's four and log σ2."""

    def __init__(self, d):
        clo, chi, cg = _curve_box(d)
        damp = d["force_n"] / d["speed_m_per_s"]
        super().__init__(clo + [math.log(damp * 1e-6)], chi + [math.log(damp * 10)], [cg + [math.log(damp * 1e-3)]])

    def model(self, p):
        return StaticFriction(stribeck=_curve(*p[:4]), viscous_n_s_per_m=math.exp(p[4]))


def gms_space(blocks: int, d, t, x, f) -> GmsSpace:
    """GMS's space (identify's), from the data's starting point and two more spreads of the total
    stiffness (equal, and 8:1 from the first block to the last) with a shorter lag: one start alone
    stalls on some block counts."""
    s = GmsSpace(blocks, t, x, f)
    g = initial_guess(s, t, x, f)
    n = blocks
    others = []
    for w in (np.ones(n), np.linspace(8.0, 1.0, n)):
        h = g.copy()
        h[:n] = np.log(d["stiffness_n_per_m"] * w / w.sum())
        h[2 * n - 1] = g[2 * n - 1] + math.log(4.0)
        others.append(np.clip(h, s.lo, s.hi))
    s.guesses = [g] + (others if n > 1 else others[:1])
    return s


#: Every model's identification search space, by its kind: ``make(elements, data, t, x, f)`` gives the
#: bounds, the starting points and the map from search coordinates to a model; ``data`` is what was
#: read off the record (force and speed scales, a stiffness, the Coulomb and static levels). The models
#: do not know how they are identified; a new model's space is its line here.
SEARCH_SPACES = {
    # log k_i, the α_i's logits, log C and the curve's four (identify's space)
    "gms": gms_space,
    # log σ0, log σ1, log σ2 and the curve's four
    "lugre": lambda n, d, t, x, f: _BristleSpace("lugre", d),
    # log σ0, log F_C
    "dahl": lambda n, d, t, x, f: _DahlSpace(d),
    # log σ0, log σ1, log σ2, the curve's four and z_ba's logistic fraction of F_C/σ0
    "elasto-plastic": lambda n, d, t, x, f: _BristleSpace("elasto-plastic", d),
    # log k_i and log W_i of each element
    "maxwell-slip": lambda n, d, t, x, f: _MaxwellSlipSpace(n, d),
    # the curve's four and log σ2
    "static": lambda n, d, t, x, f: _StaticSpace(d),
}


def search_space(kind: str, elements: int, data: dict, t, x, f):
    """The identification's search space of the model ``kind`` (:data:`SEARCH_SPACES`)."""
    make = SEARCH_SPACES.get(kind)
    if make is None:
        raise InputError(f"invalid model = {kind!r}: no identification search space; expected one of "
                         f"{', '.join(SEARCH_SPACES)}")
    return make(elements, data, t, x, f)


def nested_start(space, smaller) -> np.ndarray:
    """The coordinates in ``space`` (a GMS or Maxwell-slip space of N elements) of ``smaller``, the same
    kind's model with N − 1, its largest element split in two equal halves: a GMS block (k, α) as two
    of (k/2, α/2) (each half's force is half the block's under every motion: its sticking rate k v, its
    breakaway at α s(v) and its slip law C (α sgn v − F/s(v)) all halve), a Maxwell-slip element (k, W)
    as two of (k/2, W/2). So a search from it starts at the smaller model's fit, exactly, unless a
    bound of the box clips it."""
    n = getattr(space, "n", None)
    if isinstance(smaller, WithTerms):
        smaller = smaller.model  # the terms are fitted linearly: the model alone starts the search
    if isinstance(space, GmsSpace) and isinstance(smaller, GMS) and len(smaller.alpha) == n - 1:
        k, a = list(smaller.stiffness_n_per_m), list(smaller.alpha)
        j = int(np.argmax(a))
        k[j:j + 1], a[j:j + 1] = [k[j] / 2] * 2, [a[j] / 2] * 2
        s = smaller.stribeck
        return np.concatenate([np.log(k), np.log(a[:-1]) - math.log(a[-1]),
                               [math.log(smaller.c_n_per_s), math.log(s.coulomb_n),
                                math.log(s.static_n - s.coulomb_n), math.log(s.stribeck_velocity_m_per_s),
                                math.log(s.shape)]])
    if isinstance(space, _MaxwellSlipSpace) and isinstance(smaller, MaxwellSlip) and \
            len(smaller.thresholds_n) == n - 1:
        k, w = list(smaller.stiffness_n_per_m), list(smaller.thresholds_n)
        j = int(np.argmax(w))
        k[j:j + 1], w[j:j + 1] = [k[j] / 2] * 2, [w[j] / 2] * 2
        return np.concatenate([np.log(k), np.log(w)])
    raise InputError(f"invalid starts: {type(smaller).__name__} with its element count is not a {space_kind(space)} "
                     f"model of one element fewer than {n}")


def space_kind(space) -> str:
    return {GmsSpace: "GMS", _MaxwellSlipSpace: "Maxwell-slip"}.get(type(space), type(space).__name__)


def coordinate_names(kind: str, elements: int = 1) -> List[str]:
    """The names of a model's search coordinates, in the order of its space (:data:`SEARCH_SPACES`)."""
    curve = ["log F_C", "log (F_S - F_C)", "log V_S", "log shape"]
    n = elements
    names = {
        "gms": [f"log k_{i + 1}" for i in range(n)] + [f"logit alpha_{i + 1}" for i in range(n - 1)] + ["log C"] + curve,
        "lugre": ["log sigma0", "log sigma1", "log sigma2"] + curve,
        "elasto-plastic": ["log sigma0", "log sigma1", "log sigma2"] + curve + ["logit z_ba"],
        "dahl": ["log sigma0", "log F_C"],
        "maxwell-slip": [f"log k_{i + 1}" for i in range(n)] + [f"log W_{i + 1}" for i in range(n)],
        "static": curve + ["log sigma2"],
    }
    return names.get(kind, [])


def physical_name(coordinate: str) -> str:
    """The model parameter a logarithmic search coordinate is the logarithm of (``log C`` →
    ``c_n_per_s``, ``log k_2`` → ``stiffness_n_per_m[1]``; ``stribeck.excess_n`` is the curve's
    F_S − F_C), or "" for the others (the logits)."""
    fixed = {"log C": "c_n_per_s", "log F_C": "stribeck.coulomb_n", "log V_S": "stribeck.stribeck_velocity_m_per_s",
             "log shape": "stribeck.shape", "log sigma0": "sigma0_n_per_m", "log sigma1": "sigma1_n_s_per_m",
             "log sigma2": "viscous_n_s_per_m", "log (F_S - F_C)": "stribeck.excess_n"}
    if coordinate in fixed:
        return fixed[coordinate]
    for prefix, name in (("log k_", "stiffness_n_per_m"), ("log W_", "thresholds_n")):
        if coordinate.startswith(prefix):
            return f"{name}[{int(coordinate[len(prefix):]) - 1}]"
    return ""
