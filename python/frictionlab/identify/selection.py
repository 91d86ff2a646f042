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

import time
from pathlib import Path
from typing import Dict, Sequence

import numpy as np

from .._core import simulate_motion
from .._errors import InputError
from ..io.files import plant_to_dict
from ..models.friction import MODELS, Plant
from .motion import checked_data, fit_record, heldout_error, smooth_displacement, smoothed
from .result import IdentificationResult
from .spaces import read_off, search_space

__all__ = ["MODEL_NAMES", "identify_model", "compare_models"]

#: The models :func:`identify_model` fits, by their parameter files' names: every model a file may name.
MODEL_NAMES = tuple(MODELS)


def _space(model: str, blocks: int, t, x, f):
    return search_space(model, blocks, read_off(t, x, f), t, x, f)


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
    t, x, f = checked_data(t, x, friction, blocks)
    if model not in MODEL_NAMES:
        raise InputError(f"invalid model = {model!r}: expected one of {', '.join(repr(m) for m in MODEL_NAMES)}")
    xs = smoothed(t, x, smooth_s)
    space = _space(model, int(blocks), t, xs, f)
    best = None
    runs = 0
    for guess in space.guesses:
        p, rms, n = fit_record(space, guess, t, xs, f)
        runs += n
        if best is None or rms < best[1]:
            best = (p, rms)
    fitted = space.model(best[0])
    h_rms, h_norm = heldout_error(fitted, heldout, smooth_s) if heldout is not None else (None, None)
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
        pred = simulate_motion(fitted[r.model].model._handle, ht, hxs)["friction"]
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
