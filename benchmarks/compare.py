"""frictionlab against what a user would pick instead, side by side.

Scenario (issue "performance"): the paper's GMS-4 plant under continuous PD (k_P = 4e4, k_D = 200),
a 1 mm step, one simulated second. Error = |x(1 s) - x_ref(1 s)| against scipy DOP853 at
rtol 1e-12 / atol 1e-15 with terminal events and restarts.

How each competitor is written (python/frictionlab/reference.py):
* scipy-solve_ivp: ``solve_ivp`` with one terminal event function per block (velocity zero for a
  slipping block, breakaway margin for a sticking one) and a restart at every event, RK45 at the
  tolerances shown: what a careful user writes to get the switches right.
* python-loop: a plain fixed-step RK4 loop in pure Python with the modes checked at step ends, dt = 1e-5.
* frictionlab: RK4 with located switches (Rust), at the step sizes shown.

Then each speed target of the issue is printed as a measured ratio (>= 1 met): the PD step in 1 ms,
the speed-ups against solve_ivp and the Python loop at equal or better accuracy, the adaptive closed
loop per plant step, and the batch speed-up. The controller-step target is measured by criterion only.

The closed-loop target ("<= 60 ns per plant step") is read with the controller at Ts = 1e-4 and the
plant stepped at dt = 1e-5, the step of the issue's own reference costs (naive RK4, 134-161 ns per
step). It cannot mean one plant step per controller sample: the issue also allows the controller
step alone 50 ns, which would leave 10 ns for the plant step. The loop at Ts = dt = 1e-4 (the
default of ``fl.track``) is printed beside the targets: per plant step and per simulated second,
under the adaptive compensator and under PD, whose controller step costs 2.5 ns, so that row is
close to the plant's own cost at that step. Issue "scale" makes two targets of it, both measured in
this run: the adaptive loop within 1.3x of the PD loop, and ``fl.track`` recording every sample (its
default) within 1.3x of the same loop unrecorded. All closed-loop rows are timed from Python, so
slightly pessimistic.

Usage: python benchmarks/compare.py [--quick] [--json FILE] [--png FILE]
"""
from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

import numpy as np

import frictionlab as fl
from frictionlab import _core
from frictionlab.simulate.reference import python_rk4_pd, solve_ivp_pd

KP, KD, XREF, T_END = 4e4, 200.0, 1e-3, 1.0


def timed(fn, repeats):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def interleaved_min(fns, repeats):
    """The least time of each of `fns`, timed interleaved after one warm-up of each; and what each
    warm-up returned.

    A single run includes first-call costs and whatever the host did meanwhile; the minimum over
    interleaved repeats estimates the undisturbed cost of each, and every function sees the same host."""
    results = [fn() for fn in fns]
    times = [[] for _ in fns]
    for _ in range(repeats):
        for fn, acc in zip(fns, times):
            t0 = time.perf_counter()
            fn()
            acc.append(time.perf_counter() - t0)
    return [min(t) for t in times], results


def marginal_pair(short, long, repeats):
    """`interleaved_min` of a short and a long run, checked: a difference of two timings is only as
    good as each (CI once measured the long run as faster than the short one)."""
    (a, b), results = interleaved_min([short, long], repeats)
    if b <= a:
        raise RuntimeError(f"timing failed: the long run ({b:.3e} s) was not slower than the short one "
                           f"({a:.3e} s); the host is too noisy to measure a marginal cost")
    return a, b, results


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, short pure-Python run (under two minutes)")
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--png", metavar="FILE", default=str(Path(__file__).parent / "out" / "work_precision.png"),
                    help="the work-precision figure (default: benchmarks/out/, which git ignores)")
    args = ap.parse_args()
    plant = fl.Plant.paper()
    x_ref, _ = solve_ivp_pd(plant, KP, KD, XREF, T_END, rtol=1e-12, atol=1e-15, method="DOP853")
    results = []

    def add(name, setting, seconds_per_sim_s, x_end, steps):
        err = abs(x_end - x_ref) if x_end is not None else float("nan")
        results.append({"name": name, "setting": setting, "seconds_per_sim_second": seconds_per_sim_s,
                        "max_abs_error_m": err, "ns_per_step": seconds_per_sim_s / steps * 1e9 if steps else None})

    rep = 3 if args.quick else 9
    for dt in (4e-4, 2e-4, 1e-4, 5e-5, 1e-5):
        sec, d = timed(lambda: _core.simulate_pd_continuous(plant._handle, KP, KD, XREF, T_END,
                                                            _core.RunOptions(dt=dt, record_every=10 ** 9)), rep)
        add("frictionlab", f"dt={dt:g}", sec, float(d["x"][-1]), int(d["steps"]))
    for rtol, atol in ((1e-6, 1e-9), (1e-8, 1e-11), (1e-10, 1e-13)):
        sec, (x, nfev) = timed(lambda: solve_ivp_pd(plant, KP, KD, XREF, T_END, rtol=rtol, atol=atol), 1 if args.quick else 3)
        add("scipy-solve_ivp", f"RK45 rtol={rtol:g} atol={atol:g}", sec, x, nfev / 6)
    t_py = 0.05 if args.quick else T_END
    sec, (x, steps) = timed(lambda: python_rk4_pd(plant, KP, KD, XREF, t_py, dt=1e-5), 1)
    add("python-loop", f"RK4 dt=1e-05 step-end switching{' (timed over 0.05 s, scaled)' if args.quick else ''}",
        sec / t_py, x if not args.quick else None, steps / t_py)
    best = {}
    for r in results:
        best.setdefault(r["name"], r)
    fl_ref = next(r for r in results if r["name"] == "frictionlab" and r["setting"] == "dt=0.0001")
    print(f"machine: {platform.machine()}, {platform.processor() or platform.platform()}, python {platform.python_version()}")
    print(f"{'implementation':18s} {'setting':48s} {'s / sim s':>11s} {'|x err| [m]':>12s} {'ns/step':>9s} {'vs frictionlab dt=1e-4':>22s}")
    for r in results:
        ratio = r["seconds_per_sim_second"] / fl_ref["seconds_per_sim_second"]
        ns = f"{r['ns_per_step']:.0f}" if r["ns_per_step"] else "-"
        print(f"{r['name']:18s} {r['setting']:48s} {r['seconds_per_sim_second']:11.3e} {r['max_abs_error_m']:12.2e} {ns:>9s} {ratio:21.1f}x")
    targets, info = measure_targets(plant, results, quick=args.quick)
    print("\ntargets of the issue, each as a measured ratio (>= 1 means met):")
    for t in targets:
        print(f"  {t['target']:78s} {t['measured']:60s} ratio {t['ratio']:7.2f}  {'met' if t['ratio'] >= 1 else 'NOT met'}")
    print("  adaptive controller step <= 50 ns: a Rust-only measurement, "
          "`cargo bench -p frictionlab-sim --bench core -- controller_step_adaptive`")
    print("\nbeside them, not targets:")
    for i in info:
        print(f"  {i['what']:78s} {i['measured']}")
    if args.json:
        Path(args.json).write_text(json.dumps({"results": results, "targets": targets, "information": info, "reference_x_m": x_ref}, indent=2))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
    for name, marker in (("frictionlab", "o-"), ("scipy-solve_ivp", "s-"), ("python-loop", "^")):
        rs = [r for r in results if r["name"] == name and np.isfinite(r["max_abs_error_m"])]
        if rs:
            ax.loglog([r["seconds_per_sim_second"] for r in rs], [max(r["max_abs_error_m"], 1e-18) for r in rs], marker, label=name)
    ax.set_xlabel("wall time per simulated second [s]")
    ax.set_ylabel("|x(1 s) - x_ref| [m]")
    ax.set_title("work-precision: GMS-4 + PD, 1 mm step")
    ax.legend()
    Path(args.png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.png, dpi=120)
    print(f"wrote {args.png}")


def measure_targets(plant, results, *, quick):
    """Each speed target of the issue as ``{"target", "measured", "ratio"}`` (ratio >= 1: met), and
    measurements printed beside them that are not targets, as ``{"what", "measured", …}``."""
    ours = [r for r in results if r["name"] == "frictionlab"]
    info = []

    def fastest_within(err):
        ok = [r for r in ours if r["max_abs_error_m"] <= err]
        return min(ok, key=lambda r: r["seconds_per_sim_second"]) if ok else None

    out = []
    r = fastest_within(1e-9)
    out.append({"target": "PD step, 1 simulated s at <= 1e-9 m in <= 1 ms", "measured":
                f"{r['seconds_per_sim_second'] * 1e3:.3f} ms ({r['setting']}, {r['max_abs_error_m']:.1e} m)",
                "ratio": 1e-3 / r["seconds_per_sim_second"]})
    for name, need in (("scipy-solve_ivp", 30.0), ("python-loop", 50.0)):
        rival = next(x for x in results if x["name"] == name)  # the setting comes first
        err = rival["max_abs_error_m"] if np.isfinite(rival["max_abs_error_m"]) else 1e-8  # quick: not measured
        r = fastest_within(err)
        speedup = rival["seconds_per_sim_second"] / r["seconds_per_sim_second"]
        out.append({"target": f">= {need:g}x faster than {name} ({rival['setting']}) at equal or better accuracy",
                    "measured": f"{speedup:.0f}x ({r['setting']})", "ratio": speedup / need})
    # closed loop: the adaptive compensator on the triangle, Ts = 1e-4. The marginal cost of a plant
    # step: two run lengths, so the fixed set-up in Python cancels, divided by the difference in the
    # plant steps the runs took (the per-sample work, the controller's included, is spread over the
    # steps of a sample). The target is read with the plant stepped at dt = 1e-5 (see the docstring);
    # one plant step per sample, under the adaptive compensator and under PD, is printed beside it.
    t1, t2 = (0.5, 2.5) if quick else (1.0, 5.0)

    def per_plant_step(run):
        """`run(t_end)` -> TrackingResult, timed at t1 and t2: ns per plant step, plant steps per
        sample (Ts = 1e-4), ms per simulated second, all marginal."""
        s1, s2, runs = marginal_pair(lambda: run(t1), lambda: run(t2), 9 if quick else 15)
        steps = runs[1].plant_steps - runs[0].plant_steps
        return (s2 - s1) / steps * 1e9, steps / ((t2 - t1) / 1e-4), (s2 - s1) / (t2 - t1) * 1e3

    at_ts = {}
    for name, ctrl, dt in (("adaptive", fl.AdaptiveGMS.paper(), 1e-5), ("adaptive", fl.AdaptiveGMS.paper(), 1e-4),
                           ("PD", fl.PID.paper_pd(), 1e-4)):
        ns, per_sample, ms_per_sim_s = per_plant_step(
            lambda t_end, ctrl=ctrl, dt=dt: fl.track(plant, ctrl, fl.Triangle(), t_end_s=t_end, dt_s=dt, record_every=1000))
        measured = f"{ns:.0f} ns per plant step ({per_sample:.2f} per sample; {ms_per_sim_s:.2f} ms per sim s)"
        if dt == 1e-5:
            out.append({"target": "closed loop (GMS-4 + adaptive) <= 60 ns per plant step, Ts = 1e-4, dt = 1e-5",
                        "measured": measured, "ratio": 60.0 / ns})
        else:
            at_ts[name] = ns
            info.append({"what": f"closed loop (GMS-4 + {name}), Ts = dt = 1e-4: one plant step per sample",
                         "measured": measured, "ns_per_plant_step": ns, "ms_per_sim_second": ms_per_sim_s})
    # issue "scale", item 3, both in this run: the adaptive loop against PD at one plant step per
    # sample, and fl.track's default (every sample recorded, with the estimates, V and the model
    # error) against the same loop unrecorded
    ctrl = fl.AdaptiveGMS.paper()
    ns, _, ms_per_sim_s = per_plant_step(lambda t_end: fl.track(plant, ctrl, fl.Triangle(), t_end_s=t_end))
    info.append({"what": "the same adaptive loop recording every sample (fl.track's default)",
                 "measured": f"{ns:.0f} ns per plant step ({ms_per_sim_s:.2f} ms per sim s)",
                 "ns_per_plant_step": ns, "ms_per_sim_second": ms_per_sim_s})
    adaptive_vs_pd = at_ts["adaptive"] / at_ts["PD"]
    out.append({"target": "adaptive loop within 1.3x of the PD loop per plant step, Ts = dt = 1e-4",
                "measured": f"{adaptive_vs_pd:.2f}x ({at_ts['adaptive']:.0f} against {at_ts['PD']:.0f} ns)",
                "ratio": 1.3 / adaptive_vs_pd})
    recorded_vs_not = ns / at_ts["adaptive"]
    out.append({"target": "fl.track recording every sample within 1.3x of the unrecorded loop, Ts = dt = 1e-4",
                "measured": f"{recorded_vs_not:.2f}x ({ns:.0f} against {at_ts['adaptive']:.0f} ns)",
                "ratio": 1.3 / recorded_vs_not})
    # batch: 64 scenarios of a 3 s reversal profile, simulate_batch against a loop of simulate
    levels = [1.2, -1.1, 0.9, 1.2, -1.2, 0.3, -0.8, 1.15, -1.05, 0.0]
    n_rep = 10
    t = np.arange(len(levels) * n_rep + 1) * 0.03
    u = np.concatenate([levels] * n_rep + [[0.0]])
    profiles = [fl.ForceProfile(t, u * (0.9 + 0.2 * k / 63)) for k in range(64 if not quick else 16)]
    (serial, batch), _ = interleaved_min([lambda: [fl.simulate(plant, p, record_every=1000) for p in profiles],
                                     lambda: fl.simulate_batch(plant, profiles, record_every=1000)],
                                    3 if quick else 5)
    out.append({"target": "batch >= 1.8x on 2 cores", "measured":
                f"{serial / batch:.2f}x ({len(profiles)} scenarios x 3 s)", "ratio": serial / batch / 1.8})
    return out, info


if __name__ == "__main__":
    main()
