"""How long identifying the EMPS record takes, model by model (docs/benchmarks.md, "EMPS").

Each model of the registry identified from the benchmark's estimation set (24,841 samples at 1 kHz)
by `fl.identify_inverse` with the terms viscous, asymmetry and a 3-harmonic position map, on the whole
set; printed: the model, its parameters, model runs, seconds, and the relerr it reached.

    python benchmarks/emps_identify.py [--repeat N]
"""
import argparse
import statistics

import frictionlab as fl

MODELS = (("static", None), ("dahl", None), ("lugre", None), ("elasto-plastic", None), ("gms", 1), ("gms", 2),
          ("gms", 3), ("gms", 4), ("maxwell-slip", 2), ("maxwell-slip", 4))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    data = fl.emps.load()
    print(f"{'model':<16} {'params':>6} {'runs':>6} {'seconds':>8} {'relerr':>8}")
    for kind, n in MODELS:
        times = []
        for _ in range(args.repeat):
            f = fl.identify_inverse(data, model=kind, blocks=n, terms="viscous,asymmetry,position-map")
            times.append(f.seconds)
        label = f"{kind}-{n}" if n else kind
        print(f"{label:<16} {f.parameters:>6} {f.evaluations:>6} {statistics.median(times):>8.2f} "
              f"{f.relerr_percent:>7.3f}%", flush=True)


if __name__ == "__main__":
    main()
