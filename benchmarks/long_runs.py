"""The adaptive compensator with its defaults, one simulated hour on each reference, three seeds, ideal
sensing and with a 10 nm encoder (differenced velocity, one sample of delay): does it stay stable, and in
what range do its estimates stay?

    python benchmarks/long_runs.py [--hours H] [--json FILE] [--markdown FILE]

One hour a run at 10 kHz with one plant step per sample (about 4 s of computing each; 36 runs).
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=1.0)
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--markdown", metavar="FILE", help="the table of docs/benchmarks.md, \"Long runs\"")
    args = ap.parse_args(argv)
    t_end = 3600.0 * args.hours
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
