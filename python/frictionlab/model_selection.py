"""Identification of every friction model of the family from one kind of data, and the comparison a
user makes first: which model fits my rig.

The data are a displacement/friction time series (``t,x,friction``, as :func:`identify_gms`
takes). Each model is fitted the same way: bounded trust-region least squares (scipy) on
``F_model(x) - friction``, the model driven by the measured motion (linear between samples, solved
exactly or, for the elasto-plastic model, by sub-stepped RK4), its Jacobian by central differences
in one parallel batch, from starting points read off the data. Each model searches in unconstrained
coordinates (logarithms of its positive parameters, a logistic for the elasto-plastic z_ba
fraction), so every candidate is a valid model.

:func:`compare_models` fits every model on the training data and ranks them by their error on the
held-out data (NRMS: the RMS force error over the held-out force range), GMS and Maxwell-slip once
per element count.
"""
from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Dict, Sequence

import numpy as np

from . import _core
from ._errors import InputError
from .identify import (IdentificationResult, _checked_data, _initial_guess, _least_squares_fit, _read_off, _smoothed,
                       _Space, _heldout_error, smooth_displacement)
from .models import MODELS, Dahl, ElastoPlastic, ExponentialStribeck, LuGre, MaxwellSlip, StaticFriction

__all__ = ["MODEL_NAMES", "identify_model", "compare_models"]

#: The models :func:`identify_model` fits, by their parameter files' names: every model a file may name.
MODEL_NAMES = tuple(MODELS)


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


def gms_space(blocks: int, d, t, x, f) -> _Space:
    """GMS's space (identify's), from the data's starting point and two more spreads of the total
    stiffness (equal, and 8:1 from the first block to the last) with a shorter lag: one start alone
    stalls on some block counts."""
    s = _Space(blocks, t, x, f)
    g = _initial_guess(s, t, x, f)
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


def _space(model: str, blocks: int, t, x, f):
    return search_space(model, blocks, _read_off(t, x, f), t, x, f)


def identify_model(t, x, friction, *, model: str = "gms", blocks: int = 4, heldout=None,
                   smooth_s: float = 0.01) -> IdentificationResult:
    """Identify ``model`` (one of :data:`MODEL_NAMES`; ``blocks`` elements for GMS and Maxwell-slip)
    from a displacement/friction time series, by least squares (see the module docs). For GMS this is
    :func:`frictionlab.identify_gms` with ``method="lsq"``; ``heldout`` and ``smooth_s`` as there.

    Examples
    --------
    >>> import numpy as np, frictionlab as fl
    >>> t = np.linspace(0, 2, 2001); x = 1e-3 * np.sin(2 * np.pi * t)
    >>> f = fl.simulate_motion(fl.Dahl(sigma0_n_per_m=2e4, coulomb_n=0.8), t, x).friction
    >>> r = fl.identify_model(t, x, f, model="dahl", smooth_s=0)
    >>> round(r.model.coulomb_n, 3), r.normalised_rms_error < 1e-6
    (0.8, True)
    """
    t0 = time.perf_counter()
    t, x, f = _checked_data(t, x, friction, blocks)
    if model not in MODEL_NAMES:
        raise InputError(f"invalid model = {model!r}: expected one of {', '.join(repr(m) for m in MODEL_NAMES)}")
    xs = _smoothed(t, x, smooth_s)
    space = _space(model, int(blocks), t, xs, f)
    best = None
    runs = 0
    for guess in space.guesses:
        p, rms, n = _least_squares_fit(space, guess, t, xs, f)
        runs += n
        if best is None or rms < best[1]:
            best = (p, rms)
    fitted = space.model(best[0])
    h_rms, h_norm = _heldout_error(fitted, heldout, smooth_s) if heldout is not None else (None, None)
    return IdentificationResult(model=fitted, rms_error_n=best[1], normalised_rms_error=best[1] / float(np.ptp(f)),
                                heldout_rms_error_n=h_rms, heldout_normalised_rms_error=h_norm, method="lsq",
                                evaluations=runs, seconds=time.perf_counter() - t0, smooth_s=float(smooth_s),
                                parameters=space.dim)


def compare_models(train, heldout, *, blocks: Sequence[int] = (1, 2, 3, 4, 5, 6),
                   models: Sequence[str] = MODEL_NAMES, smooth_s: float = 0.01, out=None):
    """Fit every model on ``train`` and rank them on ``heldout`` (each a ``(t, x, friction)`` triple).

    GMS and Maxwell-slip give one row per element count in ``blocks`` (``gms-3``: three blocks); the
    others one row each. Returns a pandas DataFrame with the columns ``model, parameters, fit_nrms,
    heldout_nrms, seconds`` (NRMS: RMS force error over that data's force range), sorted by
    ``heldout_nrms``, and ``fitted``, each row's identified model object. With ``out``
    (a folder) also writes ``models.csv``, ``models.md``, ``heldout.png`` (every model's prediction
    against the held-out force), ``heldout/<model>.png`` (each model's alone) and each fitted model's
    parameter file ``params/<model>.json``
    (accepted by ``--params`` and ``--friction-params``).
    """
    import pandas as pd

    rows, fitted = [], {}
    for name in models:
        if name not in MODEL_NAMES:
            raise InputError(f"invalid models: {name!r} is not one of {', '.join(repr(m) for m in MODEL_NAMES)}")
    counts = [int(b) for b in blocks]
    if not counts or min(counts) < 1:
        raise InputError(f"invalid blocks = {list(blocks)}: element counts must be >= 1")
    for name in models:
        for n in (counts if MODELS[name].ELEMENTS else [None]):
            r = identify_model(*train, model=name, blocks=n or 1, heldout=heldout, smooth_s=smooth_s)
            label = f"{name}-{n}" if n else name
            fitted[label] = r
            rows.append({"model": label, "parameters": r.parameters, "fit_nrms": r.normalised_rms_error,
                         "heldout_nrms": r.heldout_normalised_rms_error, "seconds": r.seconds, "fitted": r.model})
    table = pd.DataFrame(rows).sort_values("heldout_nrms", kind="stable").reset_index(drop=True)
    if out is not None:
        _write_comparison(Path(out), table, fitted, heldout, smooth_s)
    return table


def _write_comparison(out: Path, table, fitted: Dict[str, IdentificationResult], heldout, smooth_s) -> None:
    import json

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .io import plant_to_dict
    from .models import Plant

    out.mkdir(parents=True, exist_ok=True)
    table.drop(columns="fitted").to_csv(out / "models.csv", index=False, float_format="%.6g")
    family = table["model"].str.replace(r"-\d+$", "", regex=True)
    best = table.iloc[0]
    others = table[family != family.iloc[0]]
    second = others.iloc[0] if len(others) else None
    lines = ["# Model comparison", "",
             "Each model fitted by least squares on the training data; NRMS is the RMS force error over the "
             "data's force range. Sorted by the held-out NRMS.", "",
             "| model | parameters | fit NRMS | held-out NRMS | seconds |", "|---|---|---|---|---|"]
    lines += [f"| {r.model} | {r.parameters} | {100 * r.fit_nrms:.3f}% | {100 * r.heldout_nrms:.3f}% | "
              f"{r.seconds:.1f} |" for r in table.itertuples()]
    if second is not None:
        lines += ["", f"First: **{best.model}**, held-out NRMS {100 * best.heldout_nrms:.3f}%; the best model of "
                      f"another family, {second.model}, {100 * second.heldout_nrms:.3f}% "
                      f"({second.heldout_nrms / best.heldout_nrms:.2f}x)."]
    (out / "models.md").write_text("\n".join(lines) + "\n")
    params = out / "params"
    params.mkdir(exist_ok=True)
    for label, r in fitted.items():
        d = plant_to_dict(Plant(mass_kg=1.0, friction=r.model))
        del d["plant"]  # prescribed motion says nothing about the mass
        (params / f"{label}.json").write_text(json.dumps(d, indent=2) + "\n")
    ht, hx, hf = (np.asarray(a, float) for a in heldout)
    hxs = smooth_displacement(ht, hx, smooth_s)
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax[0].plot(ht, hf, color="k", lw=2, label="held-out data")
    each = out / "heldout"
    each.mkdir(exist_ok=True)
    for r in table.itertuples():
        pred = _core.simulate_motion(fitted[r.model].model._handle, ht, hxs)["friction"]
        ax[0].plot(ht, pred, lw=1, label=f"{r.model} ({100 * r.heldout_nrms:.2f}%)")
        ax[1].plot(ht, pred - hf, lw=1)
        # and one figure per model: its prediction against the data, force against displacement
        f1, a1 = plt.subplots(1, 2, figsize=(10, 3.5))
        a1[0].plot(ht, hf, color="k", lw=1.5, label="held-out data")
        a1[0].plot(ht, pred, lw=1, label=r.model)
        a1[0].set(xlabel="t [s]", ylabel="friction [N]", title=f"{r.model}: held-out NRMS {100 * r.heldout_nrms:.3f}%")
        a1[0].legend(fontsize=8)
        a1[1].plot(hx * 1e3, hf, color="k", lw=1.5)
        a1[1].plot(hx * 1e3, pred, lw=1)
        a1[1].set(xlabel="x [mm]", ylabel="friction [N]")
        f1.tight_layout()
        f1.savefig(each / f"{r.model}.png", dpi=100)
        plt.close(f1)
    ax[0].set(ylabel="friction [N]", title="each model's prediction of the held-out force")
    ax[0].legend(fontsize=7, ncol=3)
    ax[1].set(xlabel="t [s]", ylabel="prediction - data [N]")
    fig.tight_layout()
    fig.savefig(out / "heldout.png", dpi=120)
    plt.close(fig)
