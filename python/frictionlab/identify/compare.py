"""Every friction model on a stage's record ``t,x,u``, against the benchmark's own baselines: the
comparison ``compare-models`` prints for real data.

The held-out split (the same for every row): the protocol's filtering over the whole record, every
model fitted on the decimated samples with ``t < t₀ + f (t_end − t₀)`` (``f = 0.8`` by default) and
scored on the rest. Rows:

* ``idim-ls`` and ``idim-ls-asymmetric``: the benchmark's IDIM-LS models (:func:`frictionlab.identify.linear.idim_ls`),
  refitted on the same training block;
* every model of the registry (GMS and Maxwell-slip once per element count) with the same terms,
  by :func:`frictionlab.identify_inverse`.

Each row: ``relerr`` (the benchmark's, ``100 ‖y − ŷ‖/‖y‖``) and ``nrms`` (the RMS error over the force
range, the project's measure for friction data) on the training and the held-out block, the
parameter count, the mass and the seconds it took. The question a comparison on a real stage asks is
whether dynamic friction is worth its parameters: :func:`dynamic_against_static` answers it with
the best dynamic model against the static one with the same terms, on the held-out block.
"""
from __future__ import annotations

import time
from typing import Dict, Optional, Sequence

import numpy as np

from .._errors import InputError
from ..models.friction import MODELS
from .inverse import InverseFit, identify_inverse
from .linear import idim_ls
from .metrics import nrms, relerr
from .protocol import protocol
from .record import Record

__all__ = ["compare_on_record", "dynamic_against_static", "DEFAULT_TERMS", "train_mask"]

#: The terms every model of a record comparison gets by default.
DEFAULT_TERMS = ("viscous", "asymmetry", "position-map")


def train_mask(data: Record, train_fraction: float, **protocol_options) -> np.ndarray:
    """The decimated samples with ``t < t₀ + train_fraction (t_end − t₀)``: the training block."""
    return protocol(data, **protocol_options).train_rows(train_fraction)


def compare_on_record(data: Record, *, models: Sequence[str] = tuple(MODELS), blocks: Sequence[int] = (1, 2, 3, 4),
                      terms: Sequence[str] = DEFAULT_TERMS, train_fraction: float = 0.8, progress=None):
    """The comparison of the module docs. Returns ``(table, fitted)``: a pandas DataFrame (one row per
    model, sorted by the held-out relerr; columns ``model, kind, terms, parameters, relerr_fit,
    relerr_heldout, nrms_fit, nrms_heldout, mass_kg, seconds``) and each model row's
    :class:`frictionlab.InverseFit`."""
    import pandas as pd

    if not 0.0 < train_fraction < 1.0:
        raise InputError(f"invalid train_fraction = {train_fraction!r}: it must be in (0, 1)")
    for name in models:
        if name not in MODELS:
            raise InputError(f"invalid models: {name!r} is not one of {', '.join(MODELS)}")
    counts = [int(b) for b in blocks]
    if not counts or min(counts) < 1:
        raise InputError(f"invalid blocks = {list(blocks)}: element counts must be >= 1")
    train = train_mask(data, train_fraction)
    rows = []
    for asym in (False, True):
        start = time.perf_counter()
        b = idim_ls(data, asymmetric=asym, train=train)
        yhat = b.y_hat
        rows.append({"model": "idim-ls-asymmetric" if asym else "idim-ls", "kind": "baseline",
                     "terms": "asymmetry" if asym else "offset", "parameters": len(b.parameters),
                     "relerr_fit": b.relerr_percent, "relerr_heldout": relerr(b.y[~train], yhat[~train]),
                     "nrms_fit": nrms(b.y[train], yhat[train]), "nrms_heldout": nrms(b.y[~train], yhat[~train]),
                     "mass_kg": b.parameters["M"], "seconds": time.perf_counter() - start})
    fitted: Dict[str, InverseFit] = {}
    for name in models:
        for n in (counts if MODELS[name].ELEMENTS else [None]):
            label = f"{name}-{n}" if n else name
            if progress:
                progress(label)
            f = identify_inverse(data, model=name, blocks=n, terms=terms, train_fraction=train_fraction)
            fitted[label] = f
            y, yhat = f.decimated_force, f.decimated_prediction
            rows.append({"model": label, "kind": "static" if name == "static" else "dynamic",
                         "terms": ",".join(f.terms), "parameters": f.parameters, "relerr_fit": f.relerr_percent,
                         "relerr_heldout": f.relerr_heldout_percent,
                         "nrms_fit": nrms(y[train], yhat[train]), "nrms_heldout": nrms(y[~train], yhat[~train]),
                         "mass_kg": f.mass_kg, "seconds": f.seconds})
    table = pd.DataFrame(rows).sort_values("relerr_heldout", kind="stable").reset_index(drop=True)
    return table, fitted


def dynamic_against_static(table) -> Optional[Dict[str, object]]:
    """The best dynamic model against the static model with the same terms, on the held-out block:
    ``{"dynamic", "static", "dynamic_relerr_heldout", "static_relerr_heldout", "winner"}`` (None without
    both kinds in ``table``)."""
    dyn = table[table["kind"] == "dynamic"]
    sta = table[table["kind"] == "static"]
    if dyn.empty or sta.empty:
        return None
    d, s = dyn.iloc[0], sta.iloc[0]
    return {"dynamic": d["model"], "static": s["model"], "dynamic_relerr_heldout": float(d["relerr_heldout"]),
            "static_relerr_heldout": float(s["relerr_heldout"]),
            "winner": d["model"] if d["relerr_heldout"] < s["relerr_heldout"] else s["model"]}


def write_comparison(out, table, fitted: Dict[str, InverseFit], train_fraction: float) -> None:
    """``models.csv``, ``models.md`` (the table, the baselines in it, and the dynamic-against-static
    line), ``heldout.png`` (the held-out block's force and each of the three best models' error) and
    each fitted model's parameter file ``params/<model>.json`` into the folder ``out``."""
    from pathlib import Path

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "models.csv", index=False, float_format="%.6g")
    lines = ["# Model comparison on a stage's record", "",
             f"Every model fitted on the first {100 * train_fraction:g}% of the record (the protocol's filtering "
             "over the whole record) and scored on the rest; relerr = 100 |y - y_hat| / |y| on the decimated "
             "force, NRMS the RMS error over the force range. Sorted by the held-out relerr.", "",
             "| model | kind | terms | parameters | relerr fit | relerr held-out | NRMS fit | NRMS held-out | mass [kg] "
             "| seconds |", "|---|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r.model} | {r.kind} | {r.terms} | {r.parameters} | {r.relerr_fit:.3f}% | {r.relerr_heldout:.3f}% | "
              f"{100 * r.nrms_fit:.3f}% | {100 * r.nrms_heldout:.3f}% | {r.mass_kg:.3f} | {r.seconds:.2f} |"
              for r in table.itertuples()]
    vs = dynamic_against_static(table)
    if vs is not None:
        lines += ["", f"Best dynamic model: **{vs['dynamic']}**, held-out relerr {vs['dynamic_relerr_heldout']:.3f}%; "
                      f"the static model with the same terms: {vs['static_relerr_heldout']:.3f}%. "
                      f"On the held-out block **{vs['winner']}** wins."]
    (out / "models.md").write_text("\n".join(lines) + "\n")
    params = out / "params"
    params.mkdir(exist_ok=True)
    for label, f in fitted.items():
        f.save(params / f"{label}.json")
    best = [m for m in table["model"] if m in fitted][:3]
    if best:
        f0 = fitted[best[0]]
        y = f0.decimated_force
        held = ~f0.train_rows
        fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        k = np.flatnonzero(held)
        ax[0].plot(k, y[k], color="k", lw=1.5, label="measured (decimated)")
        for m in best:
            ax[0].plot(k, fitted[m].decimated_prediction[k], lw=0.8, label=m)
            ax[1].plot(k, fitted[m].decimated_prediction[k] - y[k], lw=0.8, label=m)
        ax[0].set(ylabel="force [N]", title="the held-out block: measured force and the best models' prediction")
        ax[0].legend(fontsize=8)
        ax[1].set(xlabel="decimated sample", ylabel="prediction - measured [N]")
        fig.tight_layout()
        fig.savefig(out / "heldout.png", dpi=110)
        plt.close(fig)

