"""Run inside BAM's own virtual environment by benchmarks/bam_compare.py (never imported by frictionlab):
BAM's (better-actuator-models 1.0.2, Apache-2.0) own simulator scores parameter files on logs.

    python _bam_side.py LOGDIR PARAMS.json [PARAMS.json ...]

prints JSON: {params file: {log file name: BAM's score (mean |simulated - logged| position) of that log}},
each log rolled out with simulate_control=True, as bam.fit scores a trial."""
import glob
import json
import os
import sys

import numpy as np
from bam.model import load_model
from bam.simulate import Simulator


def main():
    logdir, params = sys.argv[1], sys.argv[2:]
    files = sorted(glob.glob(os.path.join(logdir, "*.json")))
    out = {}
    for p in params:
        model = load_model(p)
        scores = {}
        for f in files:
            with open(f) as fh:
                log = json.load(fh)
            log.setdefault("arm_mass", 0.0)  # as bam.logs.Logs does
            q, _, _ = Simulator(model).rollout_log(log, simulate_control=True)
            logged = np.array([e["position"] for e in log["entries"]])
            scores[os.path.basename(f)] = float(np.mean(np.abs(np.array(q) - logged)))
        out[p] = scores
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
