"""``frictionlab reproduce``: every figure and table of the paper into one folder."""
from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Iterator

import numpy as np

from .. import control as C
from ..identify.steady import PAPER_FIT_INTERVAL_M_PER_S, fit_polynomial
from ..io.table import write_csv
from ..models.friction import Plant
from . import fig3
from . import figs
from . import table1

#: Durations [s]: the adaptation stages (C.PAPER_ADAPTATION), the random-step and ramp runs; the full
#: run, and the quick one used by the tests.
FULL = {"adapt_s": tuple(s.seconds for s in C.PAPER_ADAPTATION), "random_step_s": 10.0, "ramp_s": 4.0}
QUICK = {"adapt_s": (3.0, 1.0), "random_step_s": 2.0, "ramp_s": 1.0}
#: fig4.csv and fig5.csv (every controller sample of the adaptation: 50 MB at full length) keep every
#: FIG45_EVERY-th row (rows 0, k, 2k, …, exactly those of the full files) unless ``full``.
FIG45_EVERY = 50



def _rms_of_samples(run, first: float, last: float) -> float:
    """RMS error over the fraction [first, last) of a run's recorded samples: how summary.json has always
    defined its quarters (the stages' runs joined end to end do not sit on one time grid)."""
    n = len(run.time)
    e = run.error[int(n * first):max(int(n * last), int(n * first) + 1)]
    return float(np.sqrt(np.mean(e ** 2)))

def reproduce(out, *, quick: bool = False, progress: bool = None, full: bool = False) -> Iterator[str]:
    """Write fig3..fig7 (.png + .csv), table1.csv/.md, summary.json and report.md into ``out``.

    ``full``: fig4.csv and fig5.csv at every sample (50 MB) rather than every :data:`FIG45_EVERY`-th
    (1 MB); the figures and summary.json are the same either way.

    Yields one line per stage. Deterministic: every random choice is seeded (``summary.json``
    differs between runs only in ``seconds``). Writes nothing outside ``out``.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from tqdm import tqdm

    t_start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    dur = QUICK if quick else FULL
    show = sys.stderr.isatty() if progress is None else progress
    bar = tqdm(total=9, desc="reproducing", unit="stage", disable=not show, leave=False)
    plant = Plant.paper()

    def save(fig, name):
        fig.savefig(out / name, dpi=120)
        plt.close(fig)

    # Fig. 3
    d3 = fig3.compute(plant.friction.stribeck)
    ax = fig3.plot(d3)
    save(ax[0].figure, "fig3.png")
    write_csv(out / "fig3_curve.csv", {"v": d3["v"], "s": d3["s"]}, numbers="shortest")
    write_csv(out / "fig3.csv", {"order": np.asarray(d3["order"], float), "max_abs_error": d3["max_abs_error"],
                                 "rms_error": d3["rms_error"]}, numbers="shortest")
    bar.update()
    yield f"fig3: LS errors for orders 1-10 on Ω = {PAPER_FIT_INTERVAL_M_PER_S} m/s"

    # Figs. 4-5 and Table I: adaptation under the persistently exciting multisine
    ls_beta, _, _ = fit_polynomial(plant.friction.stribeck, 4)
    true_k = list(plant.friction.stiffness_n_per_m)
    ctrl0 = C.AdaptiveGMS.paper()
    stages = [replace(s, seconds=t) for s, t in zip(C.PAPER_ADAPTATION, dur["adapt_s"])]
    ctrl, run = C.adapt_in_stages(plant, ctrl0, stages, progress=show)
    bar.update()
    starts = list(np.cumsum(dur["adapt_s"])[:-1])
    save(figs.plot_fig4(run, ls_beta, stage_starts=starts)[0].figure, "fig4.png")
    save(figs.plot_fig5(run, true_k, stage_starts=starts)[0].figure, "fig5.png")
    rows45 = slice(None) if full else slice(None, None, FIG45_EVERY)
    base = {"t": run.time, "x_ref": run.x_ref, "x": run.x}
    fig4_cols = {**base, **{f"beta_{j}": run.estimates[f"beta_{j}"] for j in range(1, 5)}}
    fig5_cols = {**base, **{k: run.estimates[k] for k in ["k_1", "k_2", "k_3", "k_4", "delta", "m", "V"]}}
    write_csv(out / "fig4.csv", {k: v[rows45] for k, v in fig4_cols.items()}, numbers="shortest")
    write_csv(out / "fig5.csv", {k: v[rows45] for k, v in fig5_cols.items()}, numbers="shortest")
    conv_beta = [float(run.estimates[f"beta_{j}"][-1]) for j in range(1, 5)]
    conv_k = [float(run.estimates[f"k_{i}"][-1]) for i in range(1, 5)]
    rows = table1.compute(ctrl0.initial_beta, ctrl0.initial_stiffness_n_per_m, conv_beta, conv_k, ls_beta, true_k)
    table1.write(rows, out)
    bar.update()
    yield f"fig4, fig5, table1: {sum(dur['adapt_s']):g} s of adaptation in {len(stages)} stages; β̂_1 = {conv_beta[0]:.4f} (LS {ls_beta[0]:.4f})"

    # Figs. 6-7: tracking after convergence, PD and PID
    refs = {"random_step": (C.RandomSteps(seed=7), dur["random_step_s"], C.RandomSteps().hold_s),
            "ramp": (C.Ramp(), dur["ramp_s"], None)}
    tracking, swings = {}, {}
    for fig_name, key in (("fig6", "random_step"), ("fig7", "ramp")):
        ref, t_end, hold = refs[key]
        res = {}
        for name, c in (("adaptive", ctrl), ("pd", C.PID.paper_pd()), ("pid", C.PID.paper_pid())):
            res[name] = C.track(plant, c, ref, t_end_s=t_end, record_every=10)
            bar.update()
        tracking[key] = {n: figs.metrics(r, hold) for n, r in res.items()}
        # how much the error still moves over the last fifth of the run: a limit cycle, or a settled error
        swings[key] = {n: float(np.ptp(r.error[int(0.8 * len(r.time)):])) for n, r in res.items()}
        save(figs.plot_tracking(res, f"{fig_name}: {key.replace('_', ' ')} (adaptive after convergence, PD, PID)")[0].figure,
             f"{fig_name}.png")
        cols = {"t": res["pd"].time, "x_ref": res["pd"].x_ref}
        for n, r in res.items():
            cols[f"x_{n}"] = r.x
            cols[f"error_{n}"] = r.error
        write_csv(out / f"{fig_name}.csv", cols, numbers="shortest")
        yield f"{fig_name}: RMS error adaptive {tracking[key]['adaptive']['rms']:.3e} m, PD {tracking[key]['pd']['rms']:.3e} m, " \
              f"PID {tracking[key]['pid']['rms']:.3e} m"

    summary = {
        "table1": {"ls": {"beta": [float(b) for b in ls_beta], "fit_interval_m_per_s": list(PAPER_FIT_INTERVAL_M_PER_S)},
                   "converged": {"beta": conv_beta, "k": conv_k},
                   "initial": {"beta": list(ctrl0.initial_beta), "k": list(ctrl0.initial_stiffness_n_per_m)},
                   "true": {"k": true_k}},
        "fig3": {"order": d3["order"], "max_abs_error": d3["max_abs_error"], "rms_error": d3["rms_error"]},
        "tracking": tracking,
        "adaptation": {"seconds_simulated": sum(dur["adapt_s"]),
                       "stages": [{"seconds": st.seconds, "reference": type(st.reference).__name__,
                                   "reference_params": vars(st.reference), "gains": st.gains} for st in stages], "rms_first_quarter": _rms_of_samples(run, 0.0, 0.25),
                       "rms_last_quarter": _rms_of_samples(run, 0.75, 1.0), "delta_bound_n": run.delta_bound_n},
        "quick": quick,
        "seconds": round(time.perf_counter() - t_start, 3),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    (out / "report.md").write_text(_report(summary, rows, swings))
    bar.update()
    bar.close()
    yield f"summary.json, report.md: {summary['seconds']:.1f} s"


#: The rules by which report.md judges the paper's claims from the run's numbers.
CONSIDERABLE = 10.0   # an error "considerable" / a tracking "unacceptable": this many times the adaptive one's
REMOVES = 5.0         # an error "removed": this many times smaller than PD's
SETTLED = 1e-3        # "settles": the mean |e| of the last fifth below this fraction of the run's largest |e|
CONSTANT = 0.05       # "a constant error": the last fifth's error swing below this fraction of its mean |e|


def _verdict(holds: bool) -> str:
    return "reproduces" if holds else "does not reproduce"


def _behaviour(m: dict, swing: float) -> str:
    """What the error does at the end of a run, by the rules above."""
    if m["steady_state"] < SETTLED * m["max"]:
        return f"settles (mean |e| over the last fifth {m['steady_state']:.2e} m, largest |e| {m['max']:.2e} m)"
    if swing < CONSTANT * m["steady_state"]:
        return f"holds a constant error of {m['steady_state']:.2e} m (it swings {swing:.1e} m over the last fifth)"
    return f"keeps oscillating: the error swings {swing:.2e} m over the last fifth (mean |e| {m['steady_state']:.2e} m)"


def _report(s: dict, rows: list, swings: dict) -> str:
    tr = s["tracking"]

    def line(key, name):
        m = tr[key][name]
        return f"| {name} | {m['rms']:.3e} | {m['max']:.3e} | {m['steady_state']:.3e} |"

    rs, ramp = tr["random_step"], tr["ramp"]
    pd_considerable = rs["pd"]["steady_state"] > CONSIDERABLE * rs["adaptive"]["steady_state"]
    pid_removes = rs["pid"]["steady_state"] < rs["pd"]["steady_state"] / REMOVES
    adaptive_tracks = rs["adaptive"]["rms"] < min(rs["pd"]["rms"], rs["pid"]["rms"]) / REMOVES
    unacceptable = all(ramp[n]["rms"] > CONSIDERABLE * ramp["adaptive"]["rms"] for n in ("pd", "pid"))
    behaviour = {n: _behaviour(ramp[n], swings["ramp"][n]) for n in ("pd", "pid")}
    cycles = {n: behaviour[n].startswith("keeps oscillating") for n in ("pd", "pid")}
    conv_ok = abs(s["table1"]["converged"]["beta"][0] / s["table1"]["ls"]["beta"][0] - 1)
    return "\n".join([
        "# Reproduction of Nilkhamhang & Sano, adaptive GMS friction compensation",
        "",
        f"Generated by `frictionlab reproduce` in {s['seconds']:.1f} s{' (quick mode: shortened runs)' if s['quick'] else ''}.",
        "Every choice the paper leaves open is listed, with its evidence, in `docs/paper-notes.md` of the repository.",
        "",
        "## Fig. 3: the Stribeck curve and its polynomial approximation",
        "![fig3](fig3.png)",
        "",
        f"Least squares on Ω = {s['table1']['ls']['fit_interval_m_per_s']} m/s (1001 uniform samples). The paper says order 4 "
        f"is a good trade-off; our errors for n = 1..10 (max |e|, N): " + ", ".join(f"{e:.2g}" for e in s["fig3"]["max_abs_error"]) + ".",
        "",
        "## Table I",
        "",
        *(["| parameter | initial | converged (ours) | LS/true (ours) | converged (paper) | LS/true (paper) | ours vs paper: converged | ours vs paper: LS/true |",
           "|---|---|---|---|---|---|---|---|"] +
          [f"| {r['parameter']} | {r['initial']:.4g} | {r['converged_ours']:.4g} | {r['ls_true_ours']:.4g} | {r['converged_paper']:.4g} | "
           f"{r['ls_true_paper']:.4g} | {100 * r['converged_rel_diff']:+.1f}% | {100 * r['ls_true_rel_diff']:+.2f}% |" for r in rows]),
        "",
        "**Claim**: the LS column is the polynomial fit of (46). **Ours**: reproduced within "
        f"{100 * max(abs(r['ls_true_rel_diff']) for r in rows[:4]):.2f}% for every β.",
        f"**Claim**: the adaptive estimates converge near the LS/true values. **Ours**: β̂_1 ends {100 * conv_ok:.1f}% from LS, "
        "and k̂ at " + ", ".join(f"{k / t:.3f}" for k, t in zip(s["table1"]["converged"]["k"], s["table1"]["true"]["k"]))
        + " × the true stiffnesses (the paper's: 0.86, 0.94, 0.90, 1.07). Adaptation ran in stages: "
        + "; ".join(f"{st['seconds']:g} s on {st['reference']}({', '.join(f'{k}={v:g}' for k, v in st['reference_params'].items())})"
                    + (f" with {', '.join(f'{k}={v:g}' for k, v in st['gains'].items())}" if st["gains"] else " with the default gains")
                    for st in s["adaptation"]["stages"])
        + ". Why stages: `docs/paper-notes.md` (\"Adaptation schedule\") measures how a faster excitation's frictional "
        "lag pulls the learned low-speed friction below the static curve, and why the stick law needs frequent reversals. "
        "The paper's converged values lie mostly below LS/true (β̂ 0–7% below; k̂_1..3 6–14% below, k̂_4 7% above).",
        "",
        "## Figs. 4 and 5: convergence under persistently exciting references (stages dotted)",
        f"(fig4.csv and fig5.csv hold every {FIG45_EVERY}th controller sample, or every one with `--full`.)",
        "",
        "![fig4](fig4.png)",
        "![fig5](fig5.png)",
        "",
        f"RMS tracking error during adaptation: {s['adaptation']['rms_first_quarter']:.3e} m in the first quarter, "
        f"{s['adaptation']['rms_last_quarter']:.3e} m in the last.",
        "",
        "## Fig. 6: random steps",
        "![fig6](fig6.png)",
        "",
        "| controller | RMS error [m] | max error [m] | steady state [m] |", "|---|---|---|---|",
        line("random_step", "adaptive"), line("random_step", "pd"), line("random_step", "pid"),
        "",
        "**Claim**: PD keeps a considerable steady-state error; PID removes it; the adaptive compensator tracks. "
        f"**Ours**: steady-state error PD {rs['pd']['steady_state']:.2e} m, PID {rs['pid']['steady_state']:.2e} m, "
        f"adaptive {rs['adaptive']['steady_state']:.2e} m. PD's error is considerable (> {CONSIDERABLE:g}× the adaptive "
        f"one's): {_verdict(pd_considerable)}; PID removes it (< PD's / {REMOVES:g}): {_verdict(pid_removes)}; the "
        f"adaptive compensator tracks (RMS < the better of PD and PID / {REMOVES:g}): {_verdict(adaptive_tracks)}.",
        "",
        "## Fig. 7: ramp",
        "![fig7](fig7.png)",
        "",
        "| controller | RMS error [m] | max error [m] | steady state [m] |", "|---|---|---|---|",
        line("ramp", "adaptive"), line("ramp", "pd"), line("ramp", "pid"),
        "",
        "**Claim**: PD and PID track the ramp unacceptably, with limit cycles from stick-slip and integral wind-up. "
        f"**Ours**: PD {behaviour['pd']}; PID {behaviour['pid']}. Unacceptable tracking (RMS > {CONSIDERABLE:g}× the "
        f"adaptive one's): {_verdict(unacceptable)}; limit cycles: PD {_verdict(cycles['pd'])}, PID "
        f"{_verdict(cycles['pid'])}. See `docs/paper-notes.md`.",
        "",
    ])
