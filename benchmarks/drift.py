"""Friction that drifts while the machine runs: which compensator holds the triangle (issue "which
compensator", the drift scenario; docs/controllers.md, "Drifting friction").

The paper's GMS plant with every friction level scaled by ``1 + (f - 1)(1 - exp(-t/tau))``
(``fl.Terms(drift_amplitude=f - 1, drift_time_constant_s=tau)``), f = 0.7, tau = 200 s; the triangle,
ideal sensing, 10 kHz; each compensator tuned on the nominal plant (the feed-forward's curve and the
model-based compensator's model the nominal ones, frozen; the observer's mass the plant's); RMS
error over the last 60 s of a 600 s run.

    python benchmarks/drift.py [--t-end 600] [--window 60] [--workers 2]
"""
import argparse
import time
from concurrent.futures import ProcessPoolExecutor

import frictionlab as fl

NAMES = ("pd", "pid", "dob", "feedforward", "model-based", "adaptive", "oracle")


def run(args):
    name, t_end, window, f, tau = args
    nominal = fl.Plant.paper()
    drifting = fl.Plant(nominal.mass_kg, fl.WithTerms(nominal.friction, fl.Terms(drift_amplitude=f - 1.0,
                                                                                 drift_time_constant_s=tau)))
    ctrl = fl.make_controller(name, nominal)
    start = time.perf_counter()
    r = fl.track(drifting, ctrl, fl.Triangle(), t_end_s=t_end, record_every=10)
    rms = r.rms(t_end - window, t_end)
    return name, rms, time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=600.0)
    ap.add_argument("--window", type=float, default=60.0)
    ap.add_argument("--factor", type=float, default=0.7)
    ap.add_argument("--tau", type=float, default=200.0)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    jobs = [(n, a.t_end, a.window, a.factor, a.tau) for n in NAMES]
    with ProcessPoolExecutor(a.workers) as pool:
        rows = list(pool.map(run, jobs))
    best = min(r[1] for r in rows)
    print(f"drift f = {a.factor:g}, tau = {a.tau:g} s; RMS over the last {a.window:g} s of {a.t_end:g} s")
    print(f"{'controller':<14} {'RMS [m]':>11} {'x best':>8} {'seconds':>8}")
    for name, rms, sec in rows:
        print(f"{name:<14} {rms:>11.3e} {rms / best:>8.1f} {sec:>8.1f}")


if __name__ == "__main__":
    main()
