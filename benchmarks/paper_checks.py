"""Recompute the numbers quoted in docs/paper-notes.md (about a minute).

Usage: python benchmarks/paper_checks.py
"""
import numpy as np

import frictionlab as fl

plant = fl.Plant.paper()
beta, _, _ = fl.fit_polynomial(plant.friction.stribeck, 4)
paper = np.array([0.9200, -516.1794, 1.37e5, -1.24e7])
from frictionlab.identify.steady import PAPER_FIT_INTERVAL_M_PER_S

print("LS beta on Omega =", PAPER_FIT_INTERVAL_M_PER_S,
      beta, "max rel diff from Table I", np.abs(beta / paper - 1).max())

for ts in (1e-4, 5e-5, 1e-5):
    rec = max(1, int(round(1e-4 / ts)))
    out = {n: fl.track(plant, c, fl.Triangle(), t_end_s=4.0, sample_s=ts, record_every=rec).rms_second_half()
           for n, c in [("pd", fl.PID.paper_pd()), ("pid", fl.PID.paper_pid()), ("oracle", fl.Oracle())]}
    ctrl, run = fl.adapt_first(plant, fl.AdaptiveGMS.paper(), 60.0, sample_s=ts)
    out["adaptive"] = fl.track(plant, ctrl, fl.Triangle(), t_end_s=4.0, sample_s=ts, record_every=rec).rms_second_half()
    V = run.estimates["V"]
    print(f"Ts={ts:g}: triangle RMS (2nd half) " + ", ".join(f"{k} {v:.4g} m" for k, v in out.items())
          + f"; PID/adaptive {out['pid'] / out['adaptive']:.0f}; multisine q1 {run.rms(0, .25 * run.time[-1]):.3g} q4 {run.rms(.75 * run.time[-1]):.3g}"
          f" ratio {run.rms(.75 * run.time[-1]) / run.rms(0, .25 * run.time[-1]):.3f}; V in [{V.min():.4g}, {V.max():.4g}]; Delta {run.delta_bound_n:.3g} N;"
          f" beta1 {run.estimates['beta_1'][-1]:.4g}")

ctrl, _ = fl.adapt_first(plant, fl.AdaptiveGMS.paper(), 60.0)
for n, c in [("pd", fl.PID.paper_pd()), ("pid", fl.PID.paper_pid()), ("adaptive", ctrl)]:
    r = fl.track(plant, c, fl.Step(1e-4), t_end_s=4.0)
    print(f"step 0.1 mm, {n}: mean |e| in windows after 0.25/0.75/1.75/3.75 s:",
          [f"{np.abs(r.error[(r.time > a) & (r.time <= a + 0.25)]).mean():.2e}" for a in (0.25, 0.75, 1.75, 3.75)])

for sp in (1e-5, 3e-5, 1e-4, 3e-4, 1e-3):
    for n, c in [("pd", fl.PID.paper_pd()), ("pid", fl.PID.paper_pid())]:
        r = fl.track(plant, c, fl.Ramp(speed_m_per_s=sp), t_end_s=4.0, record_every=10)
        h = len(r.time) // 2
        rev = int(np.sum(np.diff(np.sign(r.v[h:])) != 0))
        print(f"ramp {sp:g} m/s {n}: RMS 2nd half {r.rms_second_half():.2e} m, velocity reversals {rev}")
