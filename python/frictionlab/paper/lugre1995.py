"""The LuGre benchmark: the examples of Canudas de Wit, Olsson, Åström & Lischinsky, "A new model
for control of systems with friction", IEEE TAC 40(3), 1995, reproduced
(``frictionlab reproduce --paper lugre-1995 --out DIR``).

The paper's parameters: m = 1 kg, sigma0 = 1e5 N/m, sigma1 = sqrt(1e5) N s/m, sigma2 = 0.4 N s/m,
F_C = 1 N, F_S = 1.5 N, v_s = 1e-3 m/s, g(v) = F_C + (F_S - F_C) exp(-(v/v_s)^2). Every experiment
starts at rest at x = 0 with z = 0.

* **Presliding**: the applied force is ramped at 0.1425 N/s to 1.425 N (0.95 F_S), held, ramped to
  -1.425 N, held and ramped back: the body never slides; the displacement (tens of µm) is hysteretic.
* **Hysteresis**: the velocity is prescribed, ``v = 1e-3 (cos(w t) + 1.5)`` m/s, at w = 1, 10 and
  25 rad/s; friction against velocity opens into a loop that widens with w (frictional lag).
* **Stick-slip**: a spring k = 2 N/m whose free end moves at 0.1 m/s pulls the body; after the first
  breakaway the motion is periodic stick-slip.
* **Hunting**: a PID ``u = -K_v v - K_p (x - x_d) - K_i int (x - x_d)`` with K_p = 3, K_v = 6,
  K_i = 4 on a unit step x_d = 1 m: integral action and stiction give a limit cycle around x_d.

The closed loops are continuous-time (:func:`frictionlab.simulate_feedback`: the PID's integral is
integrated with the plant). The numbers in ``summary.json`` are read once the motion has settled:
the period is the mean of the last three intervals between crossings (stick-slip: the velocity up
through half its peak; hunting: x up through x_d), linearly interpolated between samples, and the
extremes are those of the last full period.
"""
from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Dict, Iterator, Tuple

import numpy as np

from ..io.table import write_csv
from ..models.friction import LuGre, Plant
from ..simulate.open_loop import simulate, simulate_feedback, simulate_motion

#: The presliding force profile: (time [s], force [N]) corners, linear between them.
PRESLIDING_CORNERS = ((0.0, 0.0), (10.0, 1.425), (12.0, 1.425), (32.0, -1.425), (34.0, -1.425), (54.0, 1.425))
HYSTERESIS_OMEGAS = (1.0, 10.0, 25.0)
STICK_SLIP = {"spring_n_per_m": 2.0, "pull_speed_m_per_s": 0.1}
HUNTING = {"kp": 3.0, "kv": 6.0, "ki": 4.0, "target_m": 1.0}
#: Durations [s] and steps: the full run, and the quick one the tests use.
FULL = {"stick_slip_s": 60.0, "hunting_s": 300.0, "dt": 1e-4, "loop_samples": 4000}
QUICK = {"stick_slip_s": 40.0, "hunting_s": 200.0, "dt": 2e-4, "loop_samples": 1000}


def plant() -> Plant:
    """The benchmark's plant: 1 kg under :meth:`frictionlab.LuGre.benchmark`."""
    return Plant(mass_kg=1.0, friction=LuGre.benchmark())


def presliding_force(t):
    """The presliding experiment's applied force at ``t`` [N]."""
    ts, fs = zip(*PRESLIDING_CORNERS)
    return float(np.interp(t, ts, fs))


def crossings(t: np.ndarray, y: np.ndarray, level: float) -> np.ndarray:
    """The times ``y`` rises through ``level``, linearly interpolated between samples."""
    k = np.where((y[:-1] < level) & (y[1:] >= level))[0]
    return t[k] + (level - y[k]) / (y[k + 1] - y[k]) * (t[k + 1] - t[k])


def settled_cycle(t: np.ndarray, y: np.ndarray, level: float, cycles: int = 3) -> Tuple[float, float, float]:
    """``(period, min, max)`` of a settled periodic signal: the mean of the last ``cycles`` intervals
    between up-crossings of ``level``, and the extremes over the last full period."""
    c = crossings(t, y, level)
    if len(c) < cycles + 1:
        raise ValueError(f"only {len(c)} crossings of {level:g}; the run is too short to read {cycles} periods")
    period = float(np.mean(np.diff(c[-cycles - 1:])))
    last = (t >= c[-2]) & (t <= c[-1])
    return period, float(y[last].min()), float(y[last].max())


def stick_slip_metrics(t, v) -> Dict[str, float]:
    """Period and peak velocity of settled stick-slip from a velocity record."""
    t, v = np.asarray(t), np.asarray(v)
    period, _, peak = settled_cycle(t, v, 0.5 * float(np.max(v)))
    return {"period_s": period, "peak_velocity_m_per_s": peak}


def hunting_metrics(t, x, target: float = HUNTING["target_m"]) -> Dict[str, float]:
    """Period and extremes of the settled hunting limit cycle from a position record."""
    period, lo, hi = settled_cycle(np.asarray(t), np.asarray(x), target)
    return {"period_s": period, "x_min_m": lo, "x_max_m": hi}


def compute(*, quick: bool = False) -> Dict[str, object]:
    """Every experiment's data and summary numbers."""
    d = QUICK if quick else FULL
    p = plant()
    out: Dict[str, object] = {}
    pre = simulate(p, presliding_force, t_end_s=PRESLIDING_CORNERS[-1][0], dt_s=d["dt"], record_every=10)
    k_peak = int(np.argmin(np.abs(pre.time - PRESLIDING_CORNERS[1][0])))
    out["presliding"] = {"run": pre, "summary": {
        "displacement_at_peak_force_m": float(pre.x[k_peak]),
        "max_abs_velocity_m_per_s": float(np.max(np.abs(pre.v))),
        "peak_force_n": PRESLIDING_CORNERS[1][1]}}
    loops = {}
    for w in HYSTERESIS_OMEGAS:
        period = 2 * np.pi / w
        t = np.linspace(0.0, 3 * period, 3 * d["loop_samples"] + 1)
        x = 1e-3 * (np.sin(w * t) / w + 1.5 * t)
        r = simulate_motion(p.friction, t, x)
        last = t >= 2 * period
        v_exact = 1e-3 * (np.cos(w * t) + 1.5)
        loops[w] = (v_exact[last], r.friction[last])
    widths = {}
    for w, (v, f) in loops.items():
        # the loop's width at v = 1.5 mm/s, the mean speed: friction accelerating minus decelerating
        rising = np.gradient(v) > 0
        f_up = np.interp(1.5e-3, v[rising][np.argsort(v[rising])], f[rising][np.argsort(v[rising])])
        f_down = np.interp(1.5e-3, v[~rising][np.argsort(v[~rising])], f[~rising][np.argsort(v[~rising])])
        widths[f"{w:g}"] = float(f_up - f_down)
    out["hysteresis"] = {"loops": loops, "summary": {"loop_width_at_1.5mm_per_s_n": widths}}
    ss = simulate_feedback(p, kp=STICK_SLIP["spring_n_per_m"], target_speed_m_per_s=STICK_SLIP["pull_speed_m_per_s"],
                           t_end_s=d["stick_slip_s"], dt_s=d["dt"], record_every=5)
    out["stick_slip"] = {"run": ss, "summary": stick_slip_metrics(ss.time, ss.v)}
    hu = simulate_feedback(p, kp=HUNTING["kp"], kv=HUNTING["kv"], ki=HUNTING["ki"], target_m=HUNTING["target_m"],
                           t_end_s=d["hunting_s"], dt_s=d["dt"], record_every=20)
    out["hunting"] = {"run": hu, "summary": hunting_metrics(hu.time, hu.x)}
    return out


def reproduce(out, *, quick: bool = False) -> Iterator[str]:
    """Write the four experiments' figures (PNG + CSV) and ``summary.json`` into ``out``; yields one
    line per stage."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t0 = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    data = compute(quick=quick)

    pre = data["presliding"]["run"]
    write_csv(out / "presliding.csv", {"t": pre.time, "force": pre.u, "x": pre.x, "v": pre.v, "z": pre.states[0]}, numbers="shortest")
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(pre.time, pre.x * 1e6)
    ax[0].set(xlabel="t [s]", ylabel="x [µm]", title="presliding: displacement")
    ax[1].plot(pre.u, pre.x * 1e6)
    ax[1].set(xlabel="applied force [N]", ylabel="x [µm]", title="presliding: force against displacement")
    fig.tight_layout()
    fig.savefig(out / "presliding.png", dpi=120)
    plt.close(fig)
    yield f"presliding: x at the peak force {data['presliding']['summary']['displacement_at_peak_force_m'] * 1e6:.3f} µm"

    cols = {}
    fig, ax = plt.subplots(figsize=(6, 4))
    for w, (v, f) in data["hysteresis"]["loops"].items():
        cols[f"v_w{w:g}"], cols[f"friction_w{w:g}"] = v, f
        ax.plot(v * 1e3, f, label=f"ω = {w:g} rad/s")
    ax.set(xlabel="v [mm/s]", ylabel="friction [N]", title="frictional lag: hysteresis loops")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "hysteresis.png", dpi=120)
    plt.close(fig)
    write_csv(out / "hysteresis.csv", cols, numbers="shortest")
    yield "hysteresis: loop widths " + ", ".join(
        f"{k} rad/s {v:.4f} N" for k, v in data["hysteresis"]["summary"]["loop_width_at_1.5mm_per_s_n"].items())

    for name, ylabel, series in (("stick_slip", "v [m/s]", "v"), ("hunting", "x [m]", "x")):
        r = data[name]["run"]
        write_csv(out / f"{name}.csv", {"t": r.time, "x": r.x, "v": r.v, "u": r.u, "friction": r.friction,
                                         "z": r.states[0]}, numbers="shortest")
        fig, ax = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
        ax[0].plot(r.time, getattr(r, series))
        ax[0].set(ylabel=ylabel, title=name.replace("_", "-"))
        ax[1].plot(r.time, r.friction, label="friction")
        ax[1].plot(r.time, r.u, label="applied force")
        ax[1].set(xlabel="t [s]", ylabel="[N]")
        ax[1].legend()
        fig.tight_layout()
        fig.savefig(out / f"{name}.png", dpi=120)
        plt.close(fig)
        yield f"{name}: " + ", ".join(f"{k} {v:.6g}" for k, v in data[name]["summary"].items())

    summary = {k: data[k]["summary"] for k in ("presliding", "hysteresis", "stick_slip", "hunting")}
    summary["quick"] = quick
    summary["seconds"] = round(time.perf_counter() - t0, 2)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    yield f"wrote {out / 'summary.json'} in {summary['seconds']:.1f} s"
