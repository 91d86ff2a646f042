"""The EMPS selection under three starting sets (issue 38's acceptance: the same recommendation whatever
the search starts from): every model of ``reproduce --paper emps-2019`` compared with 5 folds,

* ``default``: every model class's starting points and the nested starts (the family's smaller fit);
* ``no-nested``: the class's starting points alone;
* ``first-guess``: the class's first starting point and the nested starts.

    python benchmarks/emps_selection.py --sets default,no-nested,first-guess --out OUT.json

Prints each set's cross-validated errors, the recommendation and the seconds it took.
"""
from __future__ import annotations

import argparse
import json
import time

import frictionlab as fl
from frictionlab.identify.compare import DEFAULT_TERMS, compare_on_record

SETS = {"default": {}, "no-nested": {"nested": False}, "first-guess": {"guesses": 1}}
MODELS = ("static", "lugre", "dahl", "elasto-plastic", "gms", "maxwell-slip")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sets", default=",".join(SETS))
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    data = fl.emps.load()
    out = {}
    for name in a.sets.split(","):
        t0 = time.perf_counter()
        table, _, _, sel = compare_on_record(data, models=MODELS, blocks=(1, 2, 3, 4), terms=DEFAULT_TERMS, folds=5,
                                             **SETS[name])
        rows = {r.model: {"parameters": int(r.parameters), "relerr_fit": float(r.relerr_fit), "cv_mean": float(r.cv_mean),
                          "cv_worst": float(r.cv_worst), "cv_se": float(r.cv_se), "flagged": bool(r.flags),
                          "seconds": float(r.seconds)} for r in table.itertuples()}
        out[name] = {"recommended": sel["model"], "rule": sel["rule"], "runner_up": sel["runner_up"], "models": rows,
                     "seconds": time.perf_counter() - t0}
        print(f"{name}: recommended {sel['model']} ({sel['rule']}); {out[name]['seconds']:.0f} s", flush=True)
        for m, r in sorted(rows.items(), key=lambda kv: kv[1]["cv_mean"]):
            print(f"  {m:20s} {r['parameters']:3d}  fit {r['relerr_fit']:.3f}%  cv {r['cv_mean']:.3f}% "
                  f"(worst {r['cv_worst']:.3f}%, se {r['cv_se']:.3f})  {'flagged' if r['flagged'] else ''}", flush=True)
        with open(a.out, "w") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
