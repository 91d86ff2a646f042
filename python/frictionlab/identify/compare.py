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

import math
import re
import time
import warnings
from typing import Dict, Optional, Sequence

import numpy as np

from .._errors import InputError
from ..models.friction import MODELS
from ..models.axis import UNITS, rotary_name
from .inverse import InverseFit, identify_inverse
from .linear import idim_ls
from .metrics import nrms, relerr
from .protocol import protocol
from .record import Record, is_uniform, resample
from .spaces import coordinate_names, physical_name
from .validate import (DEFAULT_FOLDS, REDUCTION_ROUNDS, CrossValidation, cross_validate, flags, fold_rows,
                       record_folds, reduction, select)

__all__ = ["compare_on_record", "dynamic_against_static", "DEFAULT_TERMS", "train_mask", "table_in_units"]

#: The terms every model of a record comparison gets by default.
DEFAULT_TERMS = ("viscous", "asymmetry", "position-map")


def train_mask(data: Record, train_fraction: float, **protocol_options) -> np.ndarray:
    """The decimated samples with ``t < t₀ + train_fraction (t_end − t₀)``: the training block."""
    return protocol(data, **protocol_options).train_rows(train_fraction)


def _baseline_folds(data: Record, masks, asymmetric: bool) -> CrossValidation:
    errors = []
    for train, score in masks:
        b = idim_ls(data, asymmetric=asymmetric, train=train)
        errors.append(relerr(b.y[score], b.y_hat[score]))
    return CrossValidation(tuple(errors), (), ())


def compare_on_record(data: Record, *, models: Sequence[str] = tuple(MODELS), blocks: Sequence[int] = (1, 2, 3, 4),
                      terms: Sequence[str] = DEFAULT_TERMS, train_fraction: float = 0.8,
                      folds: int = DEFAULT_FOLDS, max_nfev: int = 30, bounds=None, nested: bool = True,
                      guesses: Optional[int] = None, reduce: bool = True, progress=None):
    """The comparison of the module docs. Returns ``(table, fitted, held_out, selection)``: a pandas DataFrame (one
    row per model, sorted by the cross-validated relerr; columns ``model, kind, terms, parameters,
    relerr_fit, relerr_heldout, nrms_fit, nrms_heldout, cv_mean, cv_worst, cv_se, cv_folds, flags,
    held_at_bound, held, reduced_to, mass_kg, mass_std_kg, mass_std_joint_kg, seconds``), each model row's fit on the whole record
    (:class:`frictionlab.InverseFit`, the one a user would take), its fit on the training block
    (``train_fraction``, scored on the rest) and the recommendation
    (:func:`.validate.select`). ``folds = 0``: no cross-validation (the held-out block ranks, and
    selects). ``nested=False``: no model starts from its family's smaller fit; ``guesses``: the model
    classes' first starting points only (both for checking that the selection does not hang on the
    starting set). ``reduce``: each flagged model refitted without the freedom its flags name
    (:func:`.validate.reduction`), its reduction a row ``<model>-reduced`` (the flagged row names it in
    ``reduced_to``); ``reduce=False``: flagged models are only left out of the selection.
    ``progress(label)`` before each fit."""
    import pandas as pd

    if not 0.0 < train_fraction < 1.0:
        raise InputError(f"invalid train_fraction = {train_fraction!r}: it must be in (0, 1)")
    for name in models:
        if name not in MODELS:
            raise InputError(f"invalid models: {name!r} is not one of {', '.join(MODELS)}")
    counts = sorted({int(b) for b in blocks})
    if not counts or min(counts) < 1:
        raise InputError(f"invalid blocks = {list(blocks)}: element counts must be >= 1")
    for name in bounds or {}:
        if not any(_has_parameter(m, n, name) for m in models for n in counts):
            raise InputError(f"invalid bound {name!r}: none of the models compared ({', '.join(models)}) has it")
    several = not isinstance(data, Record)
    if several:
        data = list(data)
        uniform = [r if is_uniform(r.t) else resample(r)[0] for r in data]
        train = np.concatenate([protocol(r).train_rows(train_fraction) for r in uniform])
        masks = record_folds(data, folds) if folds else []
    else:
        rec0 = data if is_uniform(data.t) else resample(data)[0]
        p = protocol(rec0)
        train = p.train_rows(train_fraction)
        masks = fold_rows(p, folds) if folds else []
    rows = []
    for asym in (() if several else (False, True)):  # the benchmark's baselines fit one record
        start = time.perf_counter()
        try:
            b = idim_ls(rec0, asymmetric=asym, train=train)
        except InputError as e:  # a motion in one direction: sgn(v) is the constant; no baseline then
            warnings.warn(f"no {'idim-ls-asymmetric' if asym else 'idim-ls'} row: {e}", stacklevel=2)
            continue
        yhat = b.y_hat
        cv = _baseline_folds(rec0, masks, asym) if masks else None
        full = idim_ls(rec0, asymmetric=asym)
        rows.append({"model": "idim-ls-asymmetric" if asym else "idim-ls", "kind": "baseline",
                     "terms": "asymmetry" if asym else "offset", "parameters": len(b.parameters),
                     "relerr_fit": full.relerr_percent, "relerr_heldout": relerr(b.y[~train], yhat[~train]),
                     "nrms_fit": nrms(b.y[train], yhat[train]), "nrms_heldout": nrms(b.y[~train], yhat[~train]),
                     **_cv_columns(cv), "flags": "", "held_at_bound": "", "held": "", "reduced_to": "",
                     "mass_kg": full.parameters["M"],
                     "mass_std_kg": full.std["M"], "mass_std_joint_kg": full.std["M"],
                     "seconds": time.perf_counter() - start})
    fitted: Dict[str, InverseFit] = {}
    held_fits: Dict[str, InverseFit] = {}
    folds_of: Dict[str, CrossValidation] = {}
    compared = {f"{m}-{c}" if MODELS[m].ELEMENTS else m for m in models for c in counts}
    for name in models:
        previous = None  # the same family's fits with one element fewer: the nested starts
        for n in (counts if MODELS[name].ELEMENTS else [None]):
            label = f"{name}-{n}" if n else name
            nested_here = nested and previous is not None and previous[0] == n - 1
            own = {k: v for k, v in (bounds or {}).items() if _has_parameter(name, n or 1, k)}
            kw = dict(model=name, blocks=n, terms=terms, max_nfev=max_nfev, bounds=own or None, guesses=guesses)
            if progress:
                progress(label)
            start = time.perf_counter()
            # a smaller model's fit starts the search as it is (nested_start takes the model out of its terms)
            f = identify_inverse(data, starts=[previous[1].plant.friction] if nested_here else (), **kw)
            h, cv = _held_out_and_folds(data, kw, train_fraction, folds, masks, progress, label,
                                        previous[2:] if nested_here else None)
            if MODELS[name].ELEMENTS:
                previous = (n, f, h, cv)
            row = _row(label, name, f, h, cv, train, time.perf_counter() - start)
            rows.append(row)
            fitted[label], held_fits[label] = f, h
            if cv is not None:
                folds_of[label] = cv
            if reduce and row["flags"]:
                start = time.perf_counter()
                target, g = _reduce(data, name, n or 1, f, kw, progress, label)
                if target is not None:
                    row["reduced_to"] = target if g is None else f"{label}-reduced"
                    if g is None and target not in compared:
                        row["reduced_to"] += " (not compared)"
                if g is not None:
                    rl = f"{label}-reduced"
                    gh, gcv = _held_out_and_folds(data, {**kw, "hold": g.protocol_options["held"]}, train_fraction,
                                                  folds, masks, progress, rl, None)
                    rows.append(_row(rl, name, g, gh, gcv, train, time.perf_counter() - start))
                    fitted[rl], held_fits[rl] = g, gh
                    if gcv is not None:
                        folds_of[rl] = gcv
    key = "cv_mean" if folds else "relerr_heldout"
    table = pd.DataFrame(rows).sort_values(key, kind="stable").reset_index(drop=True)
    candidates = [{"model": r["model"], "parameters": r["parameters"], "cv_mean": r[key],
                   "cv_se": r["cv_se"] if folds else 0.0, "flags": r["flags"], "reduced_to": r["reduced_to"]}
                  for r in rows if r["kind"] != "baseline"]
    selection = select(candidates) if candidates else None
    if selection is not None:
        selection["criterion"] = "cross-validation" if folds else "the held-out block"
        selection["folds"] = {k: v.to_dict() for k, v in folds_of.items()}
    return table, fitted, held_fits, selection


def _held_out_and_folds(data, kw: dict, train_fraction: float, folds: int, masks, progress, label: str, smaller):
    """A model's fit on the training block (scored on the rest) and its folds (None without folds);
    ``smaller``: the same family's ``(held-out fit, folds)`` with one element fewer, whose fits start
    the searches (None: no nested start)."""
    h = identify_inverse(data, train_fraction=train_fraction, uncertainty=False,
                         starts=[smaller[0].plant.friction] if smaller else (), **kw)
    cv = None
    if folds:
        cv = cross_validate(data, folds=folds, masks=masks,
                            starts=[[g.plant.friction] for g in smaller[1].fits] if smaller else (),
                            progress=(lambda i: progress(f"{label} fold {i + 1}/{folds}")) if progress else None,
                            **kw)
    return h, cv


def _row(label, name, f, h, cv, train, seconds) -> Dict[str, object]:
    y, yhat = h.decimated_force, h.decimated_prediction
    return {"model": label, "kind": "static" if name == "static" else "dynamic",
            "terms": ",".join(f.terms), "parameters": f.parameters, "relerr_fit": f.relerr_percent,
            "relerr_heldout": h.relerr_heldout_percent,
            "nrms_fit": nrms(y[train], yhat[train]), "nrms_heldout": nrms(y[~train], yhat[~train]),
            **_cv_columns(cv), "flags": "; ".join(flags(f)),
            "held_at_bound": ", ".join(f"{n} ({side})" for n, side in f.at_bound),
            "held": ", ".join(f"{k}={v}" for k, v in f.protocol_options.get("held", {}).items()), "reduced_to": "",
            "mass_kg": f.mass_kg, "mass_std_kg": f.std["mass_kg"],
            "mass_std_joint_kg": f.mass_std_joint, "seconds": seconds}


def _reduce(data, name: str, n: int, f: InverseFit, kw: dict, progress, label: str):
    """A flagged fit's reduction (:func:`.validate.reduction`), refitted up to REDUCTION_ROUNDS times:
    ``(row, None)`` for a reduction that is another model (an element fewer, the static model: its own
    row's label), ``(label, fit)`` for the refit with parameters held (flagged still if the rounds did
    not clear it), ``(None, None)`` if nothing can be removed."""
    g = f
    for _ in range(REDUCTION_ROUNDS):
        plan = reduction(g, name, n)
        if plan is None:
            break
        if "elements" in plan or "model" in plan:
            if g is not f:  # a held refit still flagged: it is the reduction, left out by its flags
                return label, g
            return (f"{name}-{plan['elements']}" if "elements" in plan else plan["model"]), None
        if progress:
            progress(f"{label} reduced")
        g = identify_inverse(data, **{**kw, "hold": plan["hold"]})
        if not flags(g):
            break
    return (None, None) if g is f else (label, g)


#: A parameter's name inside a row's text (flags, holds): a linear unit suffix, maybe an element index.
_NAME = re.compile(r"\b[a-z][a-z0-9_.]*_(?:n_s_per_m|n_per_m|m_per_s|n_per_s|n|m)(?:\[\d+\])?")
#: The mass columns of a comparison's table, and their rotary names.
_MASS_COLUMNS = {"mass_kg": "inertia_kg_m2", "mass_std_kg": "inertia_std_kg_m2",
                 "mass_std_joint_kg": "inertia_std_joint_kg_m2"}


def table_in_units(table, axis: str):
    """The comparison's table as a file of ``axis`` names it: for a rotary axis the mass columns as the
    inertia's and every parameter named in the flags and the holds in rotary units
    (``stiffness_n_per_m[0]`` → ``stiffness_n_m_per_rad[0]``); a linear table unchanged."""
    if axis != "rotary":
        return table
    out = table.rename(columns=_MASS_COLUMNS)
    for col in ("flags", "held"):
        if col in out:
            out[col] = [_NAME.sub(lambda m: rotary_name(m.group(0)), str(v)) for v in out[col]]
    return out


def _has_parameter(kind: str, elements: int, name: str) -> bool:
    return name in {physical_name(c) for c in coordinate_names(kind, elements)}


def _cv_columns(cv: Optional[CrossValidation]) -> Dict[str, object]:
    if cv is None:
        return {"cv_mean": math.nan, "cv_worst": math.nan, "cv_se": math.nan, "cv_folds": ""}
    return {"cv_mean": cv.mean, "cv_worst": cv.worst, "cv_se": cv.se,
            "cv_folds": " ".join(f"{v:.4g}" for v in cv.errors)}


def dynamic_against_static(table) -> Optional[Dict[str, object]]:
    """The best dynamic model against the static model with the same terms, by the cross-validated
    relerr where the table has it (else the held-out block's): ``{"dynamic", "static", "criterion",
    "dynamic_relerr", "static_relerr", "dynamic_relerr_heldout", "static_relerr_heldout", "winner"}``
    (None without both kinds in ``table``)."""
    key = "cv_mean" if "cv_mean" in table and table["cv_mean"].notna().any() else "relerr_heldout"
    dyn = table[table["kind"] == "dynamic"].sort_values(key, kind="stable")
    sta = table[table["kind"] == "static"].sort_values(key, kind="stable")
    if dyn.empty or sta.empty:
        return None
    d, s = dyn.iloc[0], sta.iloc[0]
    return {"dynamic": d["model"], "static": s["model"],
            "criterion": "cross-validation" if key == "cv_mean" else "the held-out block",
            "dynamic_relerr": float(d[key]), "static_relerr": float(s[key]),
            "dynamic_relerr_heldout": float(d["relerr_heldout"]), "static_relerr_heldout": float(s["relerr_heldout"]),
            "winner": d["model"] if d[key] < s[key] else s["model"]}


def fit_record_with_folds(f: InverseFit, folds: Optional[dict]) -> dict:
    """A fit's parameter file with its cross-validation in the fit record (``fit.cross_validation``)."""
    d = f.to_dict()
    if folds is not None:
        d["fit"]["cross_validation"] = folds
    return d


def write_comparison(out, table, fitted: Dict[str, InverseFit], held_out: Dict[str, InverseFit],
                     selection: Optional[dict], train_fraction: float) -> None:
    """``models.csv``, ``models.md`` (the table with the folds, the baselines in it, the recommendation
    and the dynamic-against-static line), ``heldout.png`` (the held-out block's force and each of the
    three best models' error) and each model's parameter file (its fit on the whole record, its folds in
    the fit record) ``params/<model>.json`` into the folder ``out``."""
    import json
    from pathlib import Path

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    axis = next(iter(fitted.values())).plant.axis if fitted else "linear"
    table_in_units(table, axis).to_csv(out / "models.csv", index=False, float_format="%.6g")
    folds = (selection or {}).get("folds", {})
    k = next((v["folds"] for v in folds.values()), 0)
    u = UNITS[axis]
    lines = ["# Model comparison on a stage's record", "",
             (f"Blocked cross-validation over {k} contiguous segments (each fold fitted without its segment and "
              f"a guard of the filters' support either side, driven over the whole record, scored on its segment); "
              if k else "") +
             f"the held-out block: every model fitted on the first {100 * train_fraction:g}% of the record and "
             "scored on the rest; relerr = 100 |y - y_hat| / |y| on the decimated force, NRMS the RMS error over "
             "the force range; 'fit' is the fit on the whole record. Sorted by "
             f"{'the cross-validated relerr' if k else 'the held-out relerr'}.", "",
             f"| model | kind | parameters | relerr fit | CV mean | CV worst | CV se | relerr held-out | {u.mass_name} "
             f"[{u.mass}] | flags | held at a bound | held | reduced to | seconds |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r, named in zip(table.itertuples(), table_in_units(table, axis).itertuples()):
        cv = "" if math.isnan(r.cv_mean) else f"{r.cv_mean:.3f}% | {r.cv_worst:.3f}% | {r.cv_se:.3f}%"
        lines.append(f"| {r.model} | {r.kind} | {r.parameters} | {r.relerr_fit:.3f}% | {cv or ' | | '} | "
                     f"{r.relerr_heldout:.3f}% | {r.mass_kg:.5g} ± {1.96 * r.mass_std_joint_kg:.3g} | {named.flags} | "
                     f"{r.held_at_bound} | {named.held} | {r.reduced_to} | {r.seconds:.1f} |")
    if selection is not None:
        lines += ["", f"Recommended: **{selection['model']}**, by {selection['criterion']}: {selection['rule']}. "
                      f"Runner-up: {selection['runner_up']}."]
    vs = dynamic_against_static(table)
    if vs is not None:
        lines += ["", f"Best dynamic model by {vs['criterion']}: **{vs['dynamic']}**, {vs['dynamic_relerr']:.3f}%; "
                      f"the static model with the same terms: {vs['static_relerr']:.3f}%. **{vs['winner']}** wins."]
    (out / "models.md").write_text("\n".join(lines) + "\n")
    params = out / "params"
    params.mkdir(exist_ok=True)
    for label, f in fitted.items():
        (params / f"{label}.json").write_text(json.dumps(fit_record_with_folds(f, folds.get(label)), indent=2))
    best = [m for m in table["model"] if m in held_out][:3]
    if best:
        f0 = held_out[best[0]]
        y = f0.decimated_force
        held = ~f0.train_rows
        fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        k = np.flatnonzero(held)
        ax[0].plot(k, y[k], color="k", lw=1.5, label="measured (decimated)")
        for m in best:
            ax[0].plot(k, held_out[m].decimated_prediction[k], lw=0.8, label=m)
            ax[1].plot(k, held_out[m].decimated_prediction[k] - y[k], lw=0.8, label=m)
        ax[0].set(ylabel="force [N]", title="the held-out block: measured force and the best models' prediction")
        ax[0].legend(fontsize=8)
        ax[1].set(xlabel="decimated sample", ylabel="prediction - measured [N]")
        fig.tight_layout()
        fig.savefig(out / "heldout.png", dpi=110)
        plt.close(fig)

