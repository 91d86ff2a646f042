"""The disturbance observer's bandwidth against the sample period and the delay: where the rule
``W = min(0.25 / T_s, 0.5 / (d T_s))`` (``fl.dob_cutoff_rule``) sits on the measured curve, and the
largest stable W for longer delays (docs/controllers.md, "Tuning the observer").

The paper's plant and triangle, the DOB with the plant's mass, W over a grid; each delay d of 0, 1, 2
samples, with ideal sensing and with the league's encoder (10 nm counts, 2 nm noise, differenced
velocity); RMS error over the second half of 8 s.

    python benchmarks/dob_tuning.py [--sample 1e-4]
"""
import argparse
import math
import warnings

import numpy as np

import frictionlab as fl


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sample", type=float, default=1e-4)
    ap.add_argument("--t-end", type=float, default=8.0)
    a = ap.parse_args()
    plant = fl.Plant.paper()
    ts = a.sample
    grid = [w for w in (100, 200, 400, 800, 1250, 1600, 2500, 3200, 5000, 8000, 12000, 20000) if w * ts < math.pi]
    sensings = {"ideal": fl.Sensing(),
                "encoder": fl.Sensing(encoder_resolution_m=1e-8, position_noise_m=2e-9, velocity="difference")}
    print(f"T_s = {ts:g} s; RMS error [m] over the second half of {a.t_end:g} s of the triangle")
    print(f"{'sensing':<8} {'d':>2} {'rule W':>8} | " + " ".join(f"{w:>8g}" for w in grid) + " | best W")
    for sname, sens in sensings.items():
        for d in (0, 1, 2):
            rule = fl.dob_cutoff_rule(ts, d)

            def rms(w):
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        r = fl.track(plant, fl.DOB.for_plant(plant, cutoff_rad_per_s=w), fl.Triangle(),
                                     t_end_s=a.t_end, sample_s=ts, sensing=sens,
                                     actuation=fl.Actuation(delay_samples=d), record_every=10)
                except fl.SimulationError:
                    return math.inf
                return r.rms_second_half()

            row = [rms(w) for w in grid]
            best = grid[int(np.argmin(row))]
            rr = rms(rule)
            print(f"{sname:<8} {d:>2} {rule:>8g} | " + " ".join(f"{v:>8.2e}" for v in row)
                  + f" | {best:g} (rule: {rr:.2e})")
    print("\nthe largest stable W on a grid of 250 rad/s (ideal sensing, 2 s), against the delay:")
    for d in (3, 4, 5, 6, 8, 12):
        stable = 0.0
        for w in np.arange(250.0, math.pi / ts, 250.0):
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    fl.track(plant, fl.DOB.for_plant(plant, cutoff_rad_per_s=float(w)), fl.Triangle(), t_end_s=2.0,
                             sample_s=ts, actuation=fl.Actuation(delay_samples=d), record_every=10)
            except fl.SimulationError:
                break
            stable = float(w)
        print(f"  d = {d:>2}: W = {stable:g} rad/s (W d T_s = {stable * d * ts:.2f}); the rule: "
              f"{fl.dob_cutoff_rule(ts, d):g}")


if __name__ == "__main__":
    main()
