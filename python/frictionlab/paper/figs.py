"""Figs. 4-7: convergence of the estimates, and tracking of random steps and a ramp."""
from __future__ import annotations

import numpy as np


def _mark_stages(axes, stage_starts):
    for a in axes:
        for t in stage_starts:
            a.axvline(t, color="0.6", lw=0.8, ls=":")


def plot_fig4(run, ls_beta, ax=None, stage_starts=()):
    """β̂_1..β̂_4 against time, LS values dashed; one panel each (their scales differ by 10^7).
    ``stage_starts``: times where an adaptation stage begins (dotted lines)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(4, 1, sharex=True, figsize=(7, 8), constrained_layout=True)
    for j in range(4):
        ax[j].plot(run.time, run.estimates[f"beta_{j + 1}"], label=f"β̂_{j + 1}")
        ax[j].axhline(ls_beta[j], ls="--", color="k", label="LS")
        ax[j].set_ylabel(f"β_{j + 1}")
        ax[j].legend(loc="upper right")
    ax[-1].set_xlabel("t [s]")
    ax[0].set_title("Fig. 4: polynomial Stribeck coefficients (LS dashed)")
    _mark_stages(ax, stage_starts)
    return ax


def plot_fig5(run, true_k, ax=None, stage_starts=()):
    """k̂_1..k̂_4 (true k dashed) and Δ̂ against time; ``stage_starts`` as in :func:`plot_fig4`."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(2, 1, sharex=True, figsize=(7, 6), constrained_layout=True)
    for i in range(4):
        line, = ax[0].plot(run.time, run.estimates[f"k_{i + 1}"], label=f"k̂_{i + 1}")
        ax[0].axhline(true_k[i], ls="--", color=line.get_color())
    ax[0].set_ylabel("k [N/m]")
    ax[0].legend(loc="upper right", ncol=4)
    ax[1].plot(run.time, run.estimates["delta"])
    ax[1].set_ylabel("Δ̂ [N]")
    ax[1].set_xlabel("t [s]")
    ax[0].set_title("Fig. 5: Maxwell-slip stiffnesses (true dashed) and Δ̂")
    _mark_stages(ax, stage_starts)
    return ax


def plot_tracking(results: dict, title: str, ax=None):
    """Reference and positions [mm] above, errors [µm] below (so micrometre errors are visible)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 6), constrained_layout=True)
    first = next(iter(results.values()))
    ax[0].plot(first.time, first.x_ref * 1e3, "k--", label="reference")
    for name, r in results.items():
        ax[0].plot(r.time, r.x * 1e3, label=name)
        ax[1].plot(r.time, r.error * 1e6, label=name)
    ax[0].set_ylabel("x [mm]")
    ax[0].legend(loc="upper right")
    ax[1].set_ylabel("error [µm]")
    ax[1].set_xlabel("t [s]")
    ax[1].legend(loc="upper right")
    ax[0].set_title(title)
    return ax


def metrics(r, hold_s=None) -> dict:
    """rms and max |e| over the run; steady_state: mean |e| over the last 20% of each hold, averaged."""
    out = {"rms": r.rms(), "max": float(np.abs(r.error).max())}
    if hold_s:
        ss = []
        t, e = r.time, np.abs(r.error)
        k = 0
        while (k + 1) * hold_s <= t[-1] + 1e-12:
            m = (t >= (k + 0.8) * hold_s) & (t < (k + 1) * hold_s)
            if m.any():
                ss.append(float(e[m].mean()))
            k += 1
        out["steady_state"] = float(np.mean(ss))
    else:
        n = len(r.time)
        out["steady_state"] = float(np.abs(r.error[int(0.8 * n):]).mean())
    return out
