"""Does a dynamic model beside the friction budget predict the XL330's held-out gain better? (docs/actuators.md,
"A dynamic model beside the budget").

    python benchmarks/servo_dynamic.py [--folds 100,200,400,800] [--starts 4] [--auto]
                                       [--out benchmarks/out/servo_dynamic.json]

For each held-out gain K, on the shipped processed logs: BAM's M4 law fitted on the other gains' logs
(frictionlab's search, ``fit_servo``), then ``m4-lugre`` (M4's Coulomb, Stribeck and viscous levels in a LuGre
model beside the budget, σ₀ and σ₁ free) started from that fit; each one's training and held-out score (BAM's:
the mean over logs of the mean absolute angle error) and its time. ``--auto``: also ``identify_servo(model="auto")``
over the budget models and ``m4-lugre`` (the model chosen by the trajectory folds inside the training logs, as
``frictionlab actuator identify --model auto`` chooses among the budget models), its choice and held-out score.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))

from frictionlab.actuators import BUNDLED, fit_servo, hold_out_kp, identify_servo, read_servo_logs, score  # noqa: E402
from frictionlab.actuators.identify import BUDGET_MODELS  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--folds", default="100,200,400,800")
    ap.add_argument("--starts", type=int, default=4, help="quasi-random starts per model beside the nested fits")
    ap.add_argument("--auto", action="store_true", help="also the model chosen by cross-validation, m4-lugre a candidate")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "out" / "servo_dynamic.json")
    args = ap.parse_args()
    logs = read_servo_logs(BUNDLED / "processed")
    rows = []
    print(f"{'held-out kp':>11} {'model':>9} {'train MAE':>10} {'held-out MAE':>13} {'seconds':>8}  bristles")
    for kp in (float(k) for k in args.folds.split(",")):
        train, held = hold_out_kp(logs, kp)
        chain: dict = {}
        for model in ("m4", "m4-lugre"):
            fit = fit_servo(train, "xl330", model, starts=args.starts, _chain=chain)
            f = fit.params.friction
            row = {"kp": kp, "model": model, "train_mae": fit.train_mae, "held_out_mae": score(fit.params, held),
                   "seconds": fit.seconds, "substeps": fit.params.substeps,
                   "sigma0": None if f is None else f.sigma0_n_per_m, "sigma1": None if f is None else f.sigma1_n_s_per_m}
            rows.append(row)
            bristles = "" if f is None else f"sigma0 {f.sigma0_n_per_m:.4g} N*m/rad, sigma1 {f.sigma1_n_s_per_m:.3g}"
            print(f"{kp:>11g} {model:>9} {row['train_mae']:>10.4f} {row['held_out_mae']:>13.4f} "
                  f"{row['seconds']:>8.1f}  {bristles}", flush=True)
        if args.auto:
            fit = identify_servo(logs, "xl330", "auto", validation_kp=kp, candidates=BUDGET_MODELS + ("m4-lugre",),
                                 starts=args.starts)
            rows.append({"kp": kp, "model": f"auto: {fit.params.model}", "train_mae": fit.train_mae,
                         "held_out_mae": fit.held_out["held_out_mae"], "seconds": fit.seconds,
                         "cv": {k: v for k, v in fit.held_out.items() if k.startswith("cv_")}})
            print(f"{kp:>11g} {'auto':>9} {fit.train_mae:>10.4f} {fit.held_out['held_out_mae']:>13.4f} "
                  f"{fit.seconds:>8.1f}  chose {fit.params.model}", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
