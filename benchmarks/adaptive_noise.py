"""Why the paper's compensator learns from the encoder's noise (issue 40, item 2): a diagnosis.

    python benchmarks/adaptive_noise.py [--slope-ratios | --mend]

On the league's nominal plant (examples/league.toml), the random steps and the triangle, ideal sensing
against the league's encoder (10 nm counts, 2 nm noise, differenced velocity, a sample of delay; seeds 0–2):

1. the RMS error of the last 10 s of 20 s with the paper's laws, and with the robust bound's law (31) or
   the mass law (29) frozen (its gain 1e-12: the core refuses 0);
2. one run each way recorded: the robust bound Δ̂ late in the run, the RMS of the robust and the friction
   terms, m̂ at the end.

``--slope-ratios``: instead, the paper's laws with the robust term's slope cap ρ (``robust_slope_ratio``: its
largest velocity-feedback gain near e₂ = 0 as a fraction of m̂/T_s; the default 0.5) at 0.5, 0.1, 0.03, on
the random steps, the triangle and the multisine.

``--mend``: the mend (``velocity_filter_rad_per_s``: a first-order low-pass on the measured velocity
before the compensator reads it) at 0 (the paper's), 6,000, 3,000 (the documented value, 0.3/T_s) and
1,500 rad/s, on the three references.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))

import frictionlab as fl  # noqa: E402
from frictionlab._core import track_batch  # noqa: E402
from frictionlab.control.loop import Actuation, Sensing  # noqa: E402
from frictionlab.control.references import named_reference  # noqa: E402
from frictionlab.studies.league import load_league, nominal_plant, scenario_plant  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--slope-ratios", action="store_true", help="the robust term's slope cap instead (the docs)")
    ap.add_argument("--mend", action="store_true", help="the velocity low-pass mend instead (the docs)")
    args = ap.parse_args()
    cfg = load_league(ROOT / "examples" / "league.toml")
    sc = next(s for s in cfg.scenarios if s.name == "nominal")
    plant = scenario_plant(nominal_plant(cfg), sc)
    ideal = next(s for s in cfg.sensings if s.name == "ideal")
    enc = next(s for s in cfg.sensings if s.name == "encoder")
    base = fl.AdaptiveGMS.paper()
    variants = {"paper": {}, "Δ̂ frozen": {"gamma_delta": 1e-12}, "m̂ frozen": {"gamma_m": 1e-12}}
    references = ("random-step", "triangle")
    if args.slope_ratios:
        variants = {f"ρ = {r:g}": {"robust_slope_ratio": r} for r in (0.5, 0.1, 0.03)}
        references = ("random-step", "triangle", "multisine")
    if args.mend:
        variants = {f"ω_v = {w:g}": {"velocity_filter_rad_per_s": w} for w in (0.0, 6000.0, 3000.0, 1500.0)}
        references = ("random-step", "triangle", "multisine")
    print(f"{'reference':12s} {'laws':12s} {'ideal':>10s} {'encoder':>10s} {'ratio':>6s}")
    for ref in references:
        for name, change in variants.items():
            c = dataclasses.replace(base, **change)
            jobs = []
            for se, seeds in ((ideal, [0]), (enc, list(enc.seeds))):
                for seed in seeds:
                    jobs.append((plant._handle, c._core(plant), named_reference(ref, cfg.reference_seed)._core(sc.t_end_s),
                                 Sensing(**{**se.sensing, "seed": seed})._core(),
                                 Actuation(delay_samples=se.delay_samples)._core()))
            out = track_batch(jobs, sample=cfg.sample_s, t_end=sc.t_end_s, metrics_from=sc.t_end_s - sc.window_s,
                              record_every=cfg.record_every, threads=0)
            rms = [o[0] for o in out]
            print(f"{ref:12s} {name:12s} {rms[0]:10.3e} {np.mean(rms[1:]):10.3e} {np.mean(rms[1:]) / rms[0]:6.2f}",
                  flush=True)
    if args.slope_ratios or args.mend:
        return 0
    ref = named_reference("random-step", cfg.reference_seed)
    for name, sens, act in (("ideal", None, None),
                            ("encoder", Sensing(**{**enc.sensing, "seed": 0}), Actuation(delay_samples=enc.delay_samples))):
        r = fl.track(plant, base, ref, t_end_s=sc.t_end_s, sample_s=cfg.sample_s, record_every=10, sensing=sens,
                     actuation=act)
        late = r.time > sc.t_end_s - sc.window_s
        e = r.estimates
        print(f"random steps, {name}: RMS error {np.sqrt(np.mean(r.error[late] ** 2)):.3e} m, Δ̂ late "
              f"{e['delta'][late].mean():.3e} N, robust term RMS {np.sqrt(np.mean(r.terms['robust'][late] ** 2)):.3f} N, "
              f"friction term RMS {np.sqrt(np.mean(r.terms['friction'][late] ** 2)):.3f} N, m̂ {e['m'][-1]:.4f} kg")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
