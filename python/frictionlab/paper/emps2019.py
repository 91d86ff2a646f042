"""The EMPS benchmark (Janot, Gautier & Brunot, "Data Set and Reference Models of EMPS", 2019
Workshop on Nonlinear System Identification Benchmarks), reproduced and met by frictionlab's models
(``frictionlab reproduce --paper emps-2019 --out DIR``).

1. the published IDIM-LS model (M, F_v, F_c, offset; and the asymmetric variant) from the shipped
   estimation set by the benchmark's protocol (:mod:`frictionlab.emps`), beside the published values;
2. every friction model of the registry with the terms a real stage needs (viscous, asymmetry, a
   position map) identified from ``t,x,u`` (:func:`frictionlab.identify_inverse`): relerr on the whole
   set ("direct", as the benchmark reports it) and on the last 20% of the record held out (fitted
   on the first 80%, the baselines refitted on the same block);
3. the benchmark's simulation test: the stage's own PD loop replayed on the baseline's plant and on
   the best model's (:func:`frictionlab.replay.replay`);
4. figures: measured against predicted force in time and against velocity, the residual against
   velocity and position, simulated against measured motion.

``DIR/summary.json`` holds ``baseline`` (``M``, ``F_v``, ``F_c``, ``offset``, ``relerr``, and the
asymmetric variant), ``models`` (per model: ``relerr_direct``, ``relerr_heldout``, ``mass_kg``,
``parameters``, ``seconds``), ``best_model``, ``dynamic_against_static`` and ``replay``;
``DIR/params/<model>.json`` is each model identified on the whole set.
"""
from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Iterator

from .. import emps
from ..experiments.replay import replay
from ..identify.compare import DEFAULT_TERMS, compare_on_record, dynamic_against_static
from ..identify.prediction import predict_force
from ..models.friction import ExponentialStribeck, Plant, StaticFriction
from ..models.terms import Terms, WithTerms

TRAIN_FRACTION = 0.8
#: The blocked cross-validation's folds (frictionlab.identify.validate).
FOLDS = 5


def baseline_plant(fit) -> Plant:
    """The IDIM-LS model as a frictionlab plant: the static model with F_S = F_C (no Stribeck), its
    viscous term and the offset."""
    p = fit.parameters
    curve = ExponentialStribeck(coulomb_n=p["F_c"], static_n=p["F_c"], stribeck_velocity_m_per_s=1.0, shape=1.0)
    return Plant(mass_kg=p["M"], friction=WithTerms(StaticFriction(stribeck=curve, viscous_n_s_per_m=p["F_v"]),
                                                    Terms(offset_n=p["offset"])))


def reproduce(out, *, quick: bool = False) -> Iterator[str]:
    """Write the tables, figures, ``summary.json`` and parameter files into ``out``; yields a line per stage."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_start = time.perf_counter()
    out = Path(out)
    (out / "params").mkdir(parents=True, exist_ok=True)
    data = emps.load()

    base, asym = emps.idim_ls(data), emps.idim_ls(data, asymmetric=True)
    yield (f"IDIM-LS: M {base.parameters['M']:.4f} kg, F_v {base.parameters['F_v']:.4f} N s/m, F_c "
           f"{base.parameters['F_c']:.4f} N, offset {base.parameters['offset']:.4f} N, relerr {base.relerr_percent:.4f}% "
           f"(published 4.0834%); asymmetric {asym.relerr_percent:.4f}% (published 3.1117%)")

    # quick (the tests' size): the two cheapest models, two folds, short searches
    names = ("static", "dahl") if quick else ("static", "lugre", "dahl", "elasto-plastic", "gms", "maxwell-slip")
    table, fits, _, selection = compare_on_record(
        data, models=names, blocks=(1, 2) if quick else (1, 2, 3, 4), terms=DEFAULT_TERMS,
        train_fraction=TRAIN_FRACTION, folds=2 if quick else FOLDS, max_nfev=8 if quick else 30)
    models = {}
    for r in table.itertuples():
        if r.kind == "baseline":
            continue
        direct = fits[r.model]
        direct.save(out / "params" / f"{r.model}.json")
        models[r.model] = {"kind": r.kind, "relerr_direct": r.relerr_fit, "relerr_heldout": r.relerr_heldout,
                           "cv_mean": r.cv_mean, "cv_worst": r.cv_worst, "cv_se": r.cv_se,
                           "cv_folds": selection["folds"][r.model]["relerr_percent"],
                           "cv_seconds": selection["folds"][r.model]["seconds"], "flags": r.flags,
                           "held_at_bound": r.held_at_bound, "held": r.held, "reduced_to": r.reduced_to,
                           "mass_kg": direct.mass_kg,
                           "mass_interval_kg": list(direct.intervals["mass_kg"]),
                           "mass_std_joint_kg": direct.mass_std_joint, "parameters": direct.parameters,
                           "terms": list(direct.terms), "seconds": r.seconds, "seconds_direct": direct.seconds}
        yield (f"{r.model}: relerr {r.relerr_fit:.3f}% direct, cross-validated {r.cv_mean:.3f}% (worst fold "
               f"{r.cv_worst:.3f}%), {r.relerr_heldout:.3f}% on the last {100 * (1 - TRAIN_FRACTION):.0f}%; "
               f"{direct.parameters} parameters" + (f"; flagged: {r.flags}" if r.flags else "")
               + (f"; reduced to {r.reduced_to}" if r.reduced_to else "") + (f"; holds {r.held}" if r.held else ""))
    # the baselines' held-out and cross-validated errors: the comparison's own rows
    baselines = {r.model: r for r in table.itertuples() if r.kind == "baseline"}
    sym, asy = baselines["idim-ls"], baselines["idim-ls-asymmetric"]
    best = selection["model"]
    yield f"recommended: {best} ({selection['rule']}; runner-up {selection['runner_up']})"
    vs = dynamic_against_static(table)

    rep_base = replay(baseline_plant(base), data)
    rep_best = replay(fits[best].plant, data)
    yield ("replay (position, velocity, acceleration, force %): IDIM-LS " +
           ", ".join(f"{v:.4g}" for v in rep_base.errors.values()) + f"; {best} " +
           ", ".join(f"{v:.4g}" for v in rep_best.errors.values()))

    summary = {
        "baseline": {"M": base.parameters["M"], "F_v": base.parameters["F_v"], "F_c": base.parameters["F_c"],
                     "offset": base.parameters["offset"], "relerr": base.relerr_percent,
                     "relerr_heldout": sym.relerr_heldout, "cv_mean": sym.cv_mean,
                     "relative_std_percent": base.relative_std_percent(),
                     "asymmetric": {**asym.parameters, "relerr": asym.relerr_percent,
                                    "relerr_heldout": asy.relerr_heldout, "cv_mean": asy.cv_mean},
                     "published": emps.PUBLISHED, "published_asymmetric": emps.PUBLISHED_ASYMMETRIC},
        "models": models, "best_model": best, "selection": {k: v for k, v in selection.items() if k != "folds"},
        "dynamic_against_static": vs,
        "replay": {"baseline": rep_base.errors, best: rep_best.errors,
                   "published_simulink": {"position": 0.013752, "velocity": 0.22911, "acceleration": 8.6036,
                                          "force": 5.848}},
        "quick": quick,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    _figures(out, plt, data, base, fits[best], best, rep_base, rep_best)
    (out / "report.md").write_text(_report(summary, fits[best], best))
    yield f"wrote {out} in {time.perf_counter() - t_start:.0f} s"


def _figures(out, plt, data, base, fit, label, rep_base, rep_best) -> None:
    p = emps.protocol(data)
    pb = predict_force(baseline_plant(base), data)
    pm = predict_force(fit.plant, data)
    y = p.decimated(p.u)
    td = p.decimated_times()
    yb, ym = p.decimated(pb.u_pred), p.decimated(pm.u_pred)
    vd, xd = p.decimated(p.v), p.decimated(p.x)

    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    ax[0].plot(td, y, color="k", lw=1.2, label="measured")
    ax[0].plot(td, yb, lw=0.8, label=f"IDIM-LS ({emps.relerr(y, yb):.2f}%)")
    ax[0].plot(td, ym, lw=0.8, label=f"{label} ({emps.relerr(y, ym):.2f}%)")
    ax[0].set(ylabel="force [N]", title="EMPS: measured and predicted force (decimated)")
    ax[0].legend(fontsize=8)
    ax[1].plot(td, yb - y, lw=0.8, label="IDIM-LS")
    ax[1].plot(td, ym - y, lw=0.8, label=label)
    ax[1].set(xlabel="t [s]", ylabel="predicted - measured [N]")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "force_time.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    fric = y - base.parameters["M"] * p.decimated(p.a)
    ax[0].plot(vd, fric, ".", ms=2, color="k", label="u - M a (measured)")
    ax[0].plot(vd, ym - fit.mass_kg * p.decimated(p.a), ".", ms=2, label=label)
    ax[0].set(xlabel="v [m/s]", ylabel="friction [N]", title="friction against velocity")
    ax[0].legend(fontsize=8)
    ax[1].plot(vd, yb - y, ".", ms=2, label="IDIM-LS")
    ax[1].plot(vd, ym - y, ".", ms=2, label=label)
    ax[1].set(xlabel="v [m/s]", ylabel="residual [N]", title="residual against velocity")
    ax[1].legend(fontsize=8)
    ax[2].plot(xd * 1e3, yb - y, ".", ms=2, label="IDIM-LS")
    ax[2].plot(xd * 1e3, ym - y, ".", ms=2, label=label)
    ax[2].set(xlabel="x [mm]", ylabel="residual [N]", title="residual against position")
    fig.tight_layout()
    fig.savefig(out / "force_velocity_position.png", dpi=110)
    plt.close(fig)

    full = emps.protocol(data, drop=0)
    fig, ax = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    ax[0].plot(rep_base.t, full.x * 1e3, color="k", lw=1.2, label="measured (filtered)")
    ax[0].plot(rep_base.t, rep_base.x * 1e3, lw=0.8, label="IDIM-LS")
    ax[0].plot(rep_best.t, rep_best.x * 1e3, lw=0.8, label=label)
    ax[0].set(ylabel="x [mm]", title="the stage's loop replayed: simulated and measured motion")
    ax[0].legend(fontsize=8)
    ax[1].plot(rep_base.t, (rep_base.x - full.x) * 1e6, lw=0.8, label="IDIM-LS")
    ax[1].plot(rep_best.t, (rep_best.x - full.x) * 1e6, lw=0.8, label=label)
    ax[1].set(ylabel="x error [µm]")
    ax[2].plot(rep_base.t, data.u, color="k", lw=1.0, label="measured")
    ax[2].plot(rep_best.t, rep_best.u, lw=0.6, label=label)
    ax[2].set(xlabel="t [s]", ylabel="force [N]")
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "replay.png", dpi=110)
    plt.close(fig)


def _report(s, fit, best) -> str:
    b, pub = s["baseline"], s["baseline"]["published"]
    lines = ["# EMPS benchmark (Janot, Gautier & Brunot 2019)", "",
             "## The published IDIM-LS model, reproduced", "",
             "| parameter | published | frictionlab | relative std. |", "|---|---|---|---|"]
    for k, name in (("M", "M [kg]"), ("F_v", "F_v [N s/m]"), ("F_c", "F_c [N]"), ("offset", "offset [N]")):
        lines.append(f"| {name} | {pub[k]} | {b[k]:.4f} | {b['relative_std_percent'][k]:.2f}% |")
    lines += [f"| relerr | {pub['relerr']}% | {b['relerr']:.4f}% | |",
              f"| relerr, asymmetric variant | {b['published_asymmetric']['relerr']}% | {b['asymmetric']['relerr']:.4f}% | |",
              "", f"## Every model (terms: {', '.join(fit.terms)})", "",
              "Blocked cross-validation: 5 contiguous segments, each fold fitted without its segment and a guard of "
              "the filters' support either side, scored on its segment (frictionlab.identify.validate); the "
              "held-out column: fitted on the first 80%, scored on the rest.", "",
              "| model | kind | parameters | relerr direct | CV mean | CV worst | CV folds | relerr held-out | flags | "
              "reduced to | held |",
              "|---|---|---|---|---|---|---|---|---|---|---|",
              f"| IDIM-LS | baseline | 4 | {b['relerr']:.3f}% | {b['cv_mean']:.3f}% | | | {b['relerr_heldout']:.3f}% | | | |",
              f"| IDIM-LS asymmetric | baseline | 5 | {b['asymmetric']['relerr']:.3f}% | "
              f"{b['asymmetric']['cv_mean']:.3f}% | | | {b['asymmetric']['relerr_heldout']:.3f}% | | | |"]
    for m, v in sorted(s["models"].items(), key=lambda kv: kv[1]["cv_mean"]):
        lines.append(f"| {m} | {v['kind']} | {v['parameters']} | {v['relerr_direct']:.3f}% | {v['cv_mean']:.3f}% | "
                     f"{v['cv_worst']:.3f}% | {', '.join(f'{e:.2f}' for e in v['cv_folds'])} | "
                     f"{v['relerr_heldout']:.3f}% | {v['flags']} | {v['reduced_to']} | {v['held']} |")
    sel = s["selection"]
    lines += ["", f"Recommended: **{best}**, {sel['rule']}; runner-up {sel['runner_up']}."]
    vs = s["dynamic_against_static"]
    if vs:
        lines += ["", f"Best dynamic model by {vs['criterion']}: {vs['dynamic']} ({vs['dynamic_relerr']:.3f}%) against "
                      f"the static model with the same terms ({vs['static_relerr']:.3f}%): **{vs['winner']}** wins."]
    lines += ["", f"## {best}, identified on the whole set", "",
              "| parameter | value | 95% interval |", "|---|---|---|"]
    for k, v in fit.linear.items():
        lo, hi = fit.intervals[k]
        lines.append(f"| {k} | {v:.6g} | {lo:.6g} to {hi:.6g} |")
    lines += ["", "## The loop replayed (relative errors, %)", "",
              "| plant | position | velocity | acceleration | force |", "|---|---|---|---|---|"]
    for name, e in s["replay"].items():
        lines.append(f"| {name} | " + " | ".join(f"{e[k]:.4g}" for k in ("position", "velocity", "acceleration",
                                                                          "force")) + " |")
    return "\n".join(lines) + "\n"
