"""The adaptive compensator with its defaults, one simulated hour on each reference, three seeds, ideal
sensing and with a 10 nm encoder (differenced velocity, one sample of delay): does it stay stable, and in
what range do its estimates stay?

    python benchmarks/long_runs.py [--hours H] [--json FILE] [--markdown FILE]
    python benchmarks/long_runs.py --adaptive-model [--hours H] [--json FILE] [--markdown FILE]

One hour a run at 10 kHz with one plant step per sample (about 4 s of computing each; 36 runs).

``--adaptive-model``: the adaptive model-based compensator instead, tuned by its rule for the league's
encoder (10 nm counts, 2 nm noise, differenced velocity, one sample of delay), under drift, on the triangle,
the random steps and the multisine, seeds 1–3. Each seed changes the encoder's noise, the reference's levels
and phases, *and the plant*: its mass ×U(0.9, 1.1), every friction level drifting to U(0.6, 0.8) of itself
with τ = U(100, 400) s (the league's: 0.7, 200 s), and a ripple of U(0, 0.1) F_C of period U(0.5, 2) mm,
while the compensator keeps the paper's model and mass. Reported: whether it finished, each estimate's
range over the run, and the RMS error over minute 9–10 and over the last minute (the acceptance: the
last ≤ 2× the first).
"""
import argparse
import json
import sys
import time

import numpy as np

import frictionlab as fl

REFERENCES = {
    "triangle": lambda seed: fl.Triangle(),
    "multisine": lambda seed: fl.Multisine(seed=seed),
    "fast multisine (0.7-4.3 Hz)": lambda seed: fl.Multisine(frequencies_hz=(0.7, 1.9, 4.3), seed=seed),
    "speed sweep": lambda seed: fl.SpeedSweep(),
    "random steps": lambda seed: fl.RandomSteps(seed=seed),
    "0.5 Hz sine": lambda seed: fl.Multisine(frequencies_hz=(0.5,), speed_each_m_per_s=np.pi * 1e-3, fade_s=0.1,
                                            seed=seed),
}
LOOPS = {
    "ideal": {},
    "10 nm encoder, difference, 1 sample delay": dict(
        sensing=fl.Sensing(encoder_resolution_m=1e-8, velocity="difference"), actuation=fl.Actuation(delay_samples=1)),
}


def markdown(rows) -> str:
    """One table row per loop and reference (its seeds pooled): runs finished, the worst RMS of the last
    tenth, and each estimate's range over the runs that finished."""
    out = ["| loop | reference | finished | RMS, last tenth [m] | m̂ [kg] | largest Δ̂ [N] | β̂_1 | β̂_4 | k̂_1 [N/m] "
           "| failures |", "|---|---|---|---|---|---|---|---|---|---|"]
    groups = {}
    for r in rows:
        groups.setdefault((r["loop"], r["reference"]), []).append(r)

    def span(ok, key, fmt):
        lo = min(r[key][0] for r in ok)
        hi = max(r[key][1] for r in ok)
        return f"{lo:{fmt}}..{hi:{fmt}}"

    for (loop, ref), rs in groups.items():
        ok = [r for r in rs if r["ok"]]
        fails = "; ".join(f"seed {r['seed']}: {r['error']}" for r in rs if not r["ok"])
        cells = [loop, ref, f"{len(ok)}/{len(rs)}"]
        if ok:
            cells += [f"{max(r['rms_last_tenth_m'] for r in ok):.1e}", span(ok, "m_range", ".3f"),
                      f"{max(r['delta_range'][1] for r in ok):.1e}", span(ok, "beta_1_range", ".3g"),
                      span(ok, "beta_4_range", ".3g"), span(ok, "k_1_range", ".0f")]
        else:
            cells += [""] * 6
        out.append("| " + " | ".join(cells + [fails]) + " |")
    return "\n".join(out) + "\n"


def adaptive_model_runs(t_end: float):
    """The ``--adaptive-model`` runs (module docs): one row each."""
    paper = fl.Plant.paper()
    ctrl = fl.AdaptiveModel.for_plant(paper, sample_s=1e-4, delay_samples=1, encoder_resolution_m=1e-8,
                                      position_noise_m=2e-9)
    refs = {"triangle": lambda seed: fl.Triangle(), "random steps": lambda seed: fl.RandomSteps(seed=seed),
            "multisine": lambda seed: fl.Multisine(seed=seed)}
    rows = []
    for name, make in refs.items():
        for seed in (1, 2, 3):
            rng = np.random.default_rng(seed)
            mass, factor, tau = paper.mass_kg * rng.uniform(0.9, 1.1), rng.uniform(0.6, 0.8), rng.uniform(100, 400)
            ripple, period = rng.uniform(0.0, 0.1) * 0.2, rng.uniform(0.5e-3, 2e-3)
            plant = fl.Plant(mass, fl.WithTerms(paper.friction, fl.Terms(
                drift_amplitude=factor - 1.0, drift_time_constant_s=tau, map_period_m=period, map_cos_n=(0.0,),
                map_sin_n=(ripple,))))
            loop = dict(sensing=fl.Sensing(encoder_resolution_m=1e-8, position_noise_m=2e-9, velocity="difference",
                                           seed=seed), actuation=fl.Actuation(delay_samples=1))
            t0 = time.perf_counter()
            row = {"loop": "league encoder", "reference": name, "seed": seed, "plant": {
                "mass_kg": mass, "drift_factor": factor, "drift_time_constant_s": tau, "ripple_n": ripple,
                "ripple_period_m": period}}
            try:
                r = fl.track(plant, ctrl, make(seed), t_end_s=t_end, record_every=1000, **loop)
                ranges = {k: [float(r.estimates[k].min()), float(r.estimates[k].max())] for k in
                          ("mass_estimate_kg", "level_plus", "level_minus", "offset_n")}
                bounds = {"mass_estimate_kg": ctrl.mass_bounds_kg, "level_plus": ctrl.level_bounds,
                          "level_minus": ctrl.level_bounds, "offset_n": (-ctrl.offset_max_n, ctrl.offset_max_n)}
                inside = all(bounds[k][0] <= lo and hi <= bounds[k][1] for k, (lo, hi) in ranges.items())
                t10 = min(600.0, 0.5 * t_end)  # minute 10 (a shorter run: its middle)
                at10, end = r.rms(t10 - min(60.0, 0.1 * t_end), t10), r.rms(t_end - min(60.0, 0.1 * t_end))
                row.update(ok=True, ranges=ranges, inside=inside, rms_minute_10_m=at10, rms_last_minute_m=end,
                           final_level=float(r.estimates["level_plus"][-1]),
                           true_level=1.0 + (factor - 1.0) * (1.0 - np.exp(-t_end / tau)))
            except fl.SimulationError as err:
                row.update(ok=False, error=str(err))
            row["seconds"] = round(time.perf_counter() - t0, 1)
            rows.append(row)
            if row["ok"]:
                print(f"{name:14s} seed {seed}: ok, RMS minute 10 {row['rms_minute_10_m']:.2e} m, last minute "
                      f"{row['rms_last_minute_m']:.2e} m (ratio {row['rms_last_minute_m'] / row['rms_minute_10_m']:.2f}), "
                      f"estimates in bounds: {inside}, level {row['final_level']:.4f} (true {row['true_level']:.4f}), "
                      f"m {ranges['mass_estimate_kg'][0]:.3f}..{ranges['mass_estimate_kg'][1]:.3f} (true {mass:.3f}) "
                      f"({row['seconds']} s)", flush=True)
            else:
                print(f"{name:14s} seed {seed}: FAILED: {row['error']}", flush=True)
    return rows


def adaptive_model_markdown(rows) -> str:
    out = ["| reference | seed | plant: m, drift to, τ | finished | RMS minute 10 [m] | RMS last minute [m] | ratio "
           "| estimates in bounds | λ̂⁺ at the end (true) | m̂ range [kg] |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        p = r["plant"]
        head = [r["reference"], str(r["seed"]), f"{p['mass_kg']:.3f} kg, {p['drift_factor']:.3f}, "
                f"{p['drift_time_constant_s']:.0f} s"]
        if not r["ok"]:
            out.append("| " + " | ".join(head + ["no: " + r["error"]] + [""] * 6) + " |")
            continue
        m = r["ranges"]["mass_estimate_kg"]
        out.append("| " + " | ".join(head + [
            "yes", f"{r['rms_minute_10_m']:.2e}", f"{r['rms_last_minute_m']:.2e}",
            f"{r['rms_last_minute_m'] / r['rms_minute_10_m']:.2f}", "yes" if r["inside"] else "**no**",
            f"{r['final_level']:.4f} ({r['true_level']:.4f})", f"{m[0]:.3f}..{m[1]:.3f}"]) + " |")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=1.0)
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--markdown", metavar="FILE", help="the table of docs/benchmarks.md, \"Long runs\"")
    ap.add_argument("--adaptive-model", action="store_true", help="the adaptive model-based compensator under drift")
    args = ap.parse_args(argv)
    t_end = 3600.0 * args.hours
    if args.adaptive_model:
        rows = adaptive_model_runs(t_end)
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(rows, fh, indent=1)
        if args.markdown:
            with open(args.markdown, "w") as fh:
                fh.write(adaptive_model_markdown(rows))
        bad = [r for r in rows if not r["ok"] or not r["inside"] or r["rms_last_minute_m"] > 2 * r["rms_minute_10_m"]]
        print(f"{len(rows) - len(bad)} of {len(rows)} runs finished in bounds with the last minute <= 2x minute 10")
        return 1 if bad else 0
    plant, ctrl = fl.Plant.paper(), fl.AdaptiveGMS.paper()
    rows, failures = [], 0
    for loop, kw in LOOPS.items():
        for name, make in REFERENCES.items():
            for seed in (1, 2, 3):
                t0 = time.perf_counter()
                row = {"loop": loop, "reference": name, "seed": seed}
                try:
                    r = fl.track(plant, ctrl, make(seed), t_end_s=t_end, record_every=10_000, **kw)
                    e = r.estimates
                    row.update(ok=True, rms_last_tenth_m=r.rms(0.9 * t_end), max_error_m=float(np.abs(r.error).max()),
                               **{f"{k}_range": [float(e[k].min()), float(e[k].max())]
                                  for k in ("m", "delta", "beta_1", "beta_4", "k_1", "k_4")})
                except fl.SimulationError as err:
                    failures += 1
                    row.update(ok=False, error=str(err))
                row["seconds"] = round(time.perf_counter() - t0, 1)
                rows.append(row)
                if row["ok"]:
                    print(f"{loop:42s} {name:28s} seed {seed}: ok, RMS last tenth {row['rms_last_tenth_m']:.2e} m, "
                          f"m {row['m_range'][0]:.3f}..{row['m_range'][1]:.3f}, delta {row['delta_range'][0]:.1e}.."
                          f"{row['delta_range'][1]:.1e} N, beta_1 {row['beta_1_range'][0]:.3f}..{row['beta_1_range'][1]:.3f}, "
                          f"k_1 {row['k_1_range'][0]:.0f}..{row['k_1_range'][1]:.0f} ({row['seconds']} s)", flush=True)
                else:
                    print(f"{loop:42s} {name:28s} seed {seed}: FAILED: {row['error']}", flush=True)
    print(f"{len(rows) - failures} of {len(rows)} runs of {t_end:g} simulated s finished")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write(markdown(rows))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
