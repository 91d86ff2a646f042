"""The ODrive spin-up runs identified as a user would (issue: identification that predicts what it has
not seen, item 7): each run a record on a rotary axis, several records in one fit, a non-uniform clock
resampled with its error stated, validated by 5 folds of 10 consecutive runs.

    python benchmarks/odrive_spinups.py --data DIR/spinup_4_nocomp.csv --out OUT [--models static,gms]

The data are not shipped with frictionlab: G. Chen's measurements of an unloaded BLDC motor on an ODrive
v3 (github.com/gchenfc/ODrive, analysis/cogging_torque/, commit 54611550, MIT licence, ODrive Robotics);
the columns are run, set_current_a, t_s, position_counts (8192 a revolution), iq_a. x is in rad
(counts 2π/8192) and u the measured current iq [A]: the torque constant is not known, so the "mass" is
the inertia over the torque constant, J/k_t [A s²/rad], and every friction level is in A.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from frictionlab.identify import Record
from frictionlab.identify.compare import compare_on_record, table_in_units
from frictionlab.identify.record import resample
from frictionlab.io import read_csv_columns

COUNTS_PER_REV = 8192


def records(path):
    c = read_csv_columns(path, ["run", "set_current_a", "t_s", "position_counts", "iq_a"])
    out = []
    for r in np.unique(c["run"]):
        m = c["run"] == r
        out.append(Record(t=c["t_s"][m], x=c["position_counts"][m] * 2 * math.pi / COUNTS_PER_REV, u=c["iq_a"][m],
                          axis="rotary", meta={"run": int(r), "set_current_a": float(c["set_current_a"][m][0])}))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--models", default="static,dahl,lugre,gms,maxwell-slip")
    ap.add_argument("--blocks", default="1,2")
    ap.add_argument("--folds", type=int, default=5)
    a = ap.parse_args()
    recs = records(a.data)
    steps = np.concatenate([np.diff(r.t) for r in recs])
    errs = [resample(r)[1] for r in recs]
    clock = {"records": len(recs), "step_median_s": float(np.median(steps)), "step_std_s": float(np.std(steps)),
             "step_min_s": float(steps.min()), "step_max_s": float(steps.max()),
             "resampling_x_error_rad_max": max(e["x_error"] for e in errs),
             "resampling_u_error_a_max": max(e["u_error"] for e in errs)}
    print(json.dumps(clock, indent=1))
    t0 = time.perf_counter()
    table, fitted, held, sel = compare_on_record(
        recs, models=a.models.split(","), blocks=[int(b) for b in a.blocks.split(",")], terms=("viscous", "asymmetry"),
        folds=a.folds, progress=lambda m: print(f"{time.perf_counter() - t0:7.1f} s  {m}", flush=True))
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    table_in_units(table, "rotary").to_csv(out / "models.csv", index=False, float_format="%.6g")
    for label, f in fitted.items():
        f.save(out / f"{label}.json")
    summary = {"clock": clock, "selection": {k: v for k, v in sel.items() if k != "folds"}, "folds": sel["folds"],
               "seconds": time.perf_counter() - t0}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    cols = ["model", "parameters", "relerr_fit", "cv_mean", "cv_worst", "cv_se", "mass_kg", "mass_std_joint_kg",
            "flags"]
    print(table[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print("recommended:", sel["model"], "-", sel["rule"])


if __name__ == "__main__":
    main()
