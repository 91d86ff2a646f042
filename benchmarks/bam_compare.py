"""frictionlab against BAM on BAM's own XL330 logs, one gain held out at a time (docs/actuators.md).

    python benchmarks/bam_compare.py [--trials N] [--bam-model m3] [--folds 100,200,400,800] [--venv DIR]
                                     [--out benchmarks/out/bam_compare.json] [--write-reference]

For each held-out gain K (BAM's ``--validation_kp``):

* **BAM's published parameters** (params/m1..m6.json, shipped with frictionlab) scored on the logs with kp = K
  by BAM's own simulator (not held out: whether BAM fitted them on these logs is not stated);
* **frictionlab** (``identify_servo(model="auto")``: the model chosen by leave-one-gain-out CV inside the
  training logs, then fitted on them), its held-out score and its time, and the same for the one model class
  of BAM's fit below (``--bam-model``);
* **BAM's own fit** (``python -m bam.fit --validation_kp K --trials N``, CMA-ES through optuna, the other
  logs) at the stated trial count, its time, and its held-out score by BAM's simulator. BAM's default is
  100,000 trials; the benchmark times N and states the extrapolation.

BAM (better-actuator-models 1.0.2, Apache-2.0; pure Python, it asks for Python 3.12 but runs on 3.11) is
installed into its own virtual environment (``--venv``, default benchmarks/out/bam-venv) with
``pip install --no-deps --ignore-requires-python`` and its imports (numpy, colorama, optuna, cmaes, wandb,
run with WANDB_MODE=disabled); never into frictionlab's. Where it cannot be installed the BAM columns are
skipped with the reason. ``--write-reference`` rewrites tests/data/bam_reference.json (BAM's score of every
log under every published model) from BAM's own simulator.
"""
from __future__ import annotations

import argparse
import gzip
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))

from frictionlab.actuators import BUNDLED, hold_out_kp, identify_servo, read_servo_logs  # noqa: E402

BAM_SPEC = "better-actuator-models==1.0.2"
BAM_IMPORTS = ["numpy", "colorama", "optuna", "cmaes", "wandb"]
SIDE = Path(__file__).resolve().parent / "_bam_side.py"


def bam_python(venv: Path):
    """BAM's interpreter, installing it first; (python, None) or (None, why not)."""
    py = venv / "bin" / "python"
    try:
        if not py.exists():
            subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, capture_output=True)
        ok = subprocess.run([str(py), "-c", "import bam, optuna, cmaes, wandb, colorama"],
                            capture_output=True)
        if ok.returncode != 0:
            pip = [str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
            subprocess.run(pip + ["--no-deps", "--ignore-requires-python", BAM_SPEC], check=True, capture_output=True)
            subprocess.run(pip + BAM_IMPORTS, check=True, capture_output=True)
        return py, None
    except (subprocess.CalledProcessError, OSError) as e:
        err = getattr(e, "stderr", b"") or b""
        return None, f"BAM could not be installed into {venv}: {err.decode(errors='replace')[-300:] or e}"


def unpacked_logs(folder: Path) -> Path:
    """The shipped logs as plain *.json in a temporary folder (BAM globs *.json)."""
    out = Path(tempfile.mkdtemp(prefix="bam-logs-"))
    for f in sorted(folder.glob("*.json.gz")):
        (out / f.name[:-3]).write_bytes(gzip.decompress(f.read_bytes()))
    return out


def bam_scores(py: Path, logdir: Path, params: list) -> dict:
    r = subprocess.run([str(py), str(SIDE), str(logdir), *map(str, params)], check=True, capture_output=True, text=True)
    return json.loads(r.stdout)


def bam_fit(py: Path, logdir: Path, model: str, kp: int, trials: int, work: Path):
    out = work / f"bam_{model}_{kp}.json"
    env = {**os.environ, "WANDB_MODE": "disabled"}
    t0 = time.perf_counter()
    subprocess.run([str(py), "-m", "bam.fit", "--logdir", str(logdir), "--actuator", "xl330", "--model", model,
                    "--trials", str(trials), "--validation_kp", str(kp), "--output", str(out)],
                   check=True, capture_output=True, cwd=work, env=env)
    return out, time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=2000, help="BAM's CMA-ES trials per fit (its default: 100,000)")
    ap.add_argument("--bam-model", default="m3", help="the model class BAM fits (and frictionlab beside it)")
    ap.add_argument("--folds", default="100,200,400,800")
    ap.add_argument("--venv", type=Path, default=ROOT / "benchmarks" / "out" / "bam-venv")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "out" / "bam_compare.json")
    ap.add_argument("--starts", type=int, default=4, help="frictionlab's starts per model")
    ap.add_argument("--supply", default="entries", help="frictionlab's supply option (entries, log, auto)")
    ap.add_argument("--integration", default="semi-implicit",
                    help="frictionlab's integration option (semi-implicit, bam, auto)")
    ap.add_argument("--write-reference", action="store_true")
    args = ap.parse_args()
    folds = [int(k) for k in args.folds.split(",")]
    logs = read_servo_logs(BUNDLED / "processed")
    names = {g.path: f"{g.name}.json" for g in logs}  # the files BAM reads
    published = [BUNDLED / "params" / f"m{i}.json" for i in range(1, 7)]
    py, why = bam_python(args.venv)
    if py is None:
        print(f"skipped BAM's side: {why}")
    logdir = unpacked_logs(BUNDLED / "processed")
    work = Path(tempfile.mkdtemp(prefix="bam-fit-"))
    result = {"machine": os.uname().machine, "cpus": os.cpu_count(), "trials": args.trials, "folds": {}}
    pub = bam_scores(py, logdir, published) if py else {}
    if args.write_reference and pub:
        ref = ROOT / "tests" / "data" / "bam_reference.json"
        ref.write_text(json.dumps({"what": json.loads(ref.read_text())["what"],
                                   "scores": {Path(k).stem: v for k, v in pub.items()}}, indent=1))
        print(f"wrote {ref}")
    rows = []
    for kp in folds:
        train, held = hold_out_kp(logs, kp)
        fold = {}
        for p, per_log in pub.items():
            fold[f"bam_published_{Path(p).stem}"] = float(np.mean([per_log[names[g.path]] for g in held]))
        t0 = time.perf_counter()
        auto = identify_servo(logs, "xl330", "auto", validation_kp=kp, starts=args.starts, supply=args.supply,
                              integration=args.integration)
        fold["frictionlab_auto"] = auto.held_out["held_out_mae"]
        fold["frictionlab_auto_model"] = "/".join((auto.params.model, auto.params.supply, auto.params.integration))
        fold["frictionlab_auto_seconds"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        same = identify_servo(logs, "xl330", args.bam_model, validation_kp=kp, starts=args.starts, supply=args.supply,
                              integration=args.integration)
        fold[f"frictionlab_{args.bam_model}"] = same.held_out["held_out_mae"]
        fold[f"frictionlab_{args.bam_model}_seconds"] = time.perf_counter() - t0
        if py:
            out, seconds = bam_fit(py, logdir, args.bam_model, kp, args.trials, work)
            per_log = bam_scores(py, logdir, [out])[str(out)]
            fold[f"bam_fit_{args.bam_model}"] = float(np.mean([per_log[names[g.path]] for g in held]))
            fold[f"bam_fit_{args.bam_model}_seconds"] = seconds
        result["folds"][kp] = fold
        rows.append((kp, fold))
        print(json.dumps({kp: fold}), flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1))
    m = args.bam_model
    print("\nheld-out MAE [rad] by fold (the logs with kp = K; BAM's published models are not held out)")
    head = f"{'kp':>5} {'BAM pub best':>14} {'BAM fit ' + m:>12} {'fl auto':>10} {'fl ' + m:>8} {'fl auto s':>10} "
    head += f"{'fl ' + m + ' s':>8} {'BAM ' + m + ' s':>10}  fl auto's choice"
    print(head)
    for kp, f in rows:
        pubs = {k: v for k, v in f.items() if k.startswith("bam_published_")}
        best = min(pubs, key=pubs.get) if pubs else None
        bam_fit_s = f.get(f"bam_fit_{m}_seconds", float("nan"))
        print(f"{kp:>5} {(f'{pubs[best]:.4f} ' + best[-2:]) if best else '—':>14} "
              f"{f.get(f'bam_fit_{m}', float('nan')):>12.4f} {f['frictionlab_auto']:>10.4f} "
              f"{f[f'frictionlab_{m}']:>8.4f} {f['frictionlab_auto_seconds']:>10.1f} {f[f'frictionlab_{m}_seconds']:>8.1f} "
              f"{bam_fit_s:>10.1f}  {f['frictionlab_auto_model']}")
    if py:
        per_trial = np.mean([f[f"bam_fit_{m}_seconds"] for _, f in rows]) / args.trials
        print(f"\nBAM's fit: {per_trial * 1e3:.1f} ms a trial here; its default 100,000 trials would take about "
              f"{per_trial * 1e5 / 3600:.1f} h a fit")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
