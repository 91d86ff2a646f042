"""compare-models on synthetic data: friction under prescribed motion from a GMS plant and from the
1995 LuGre plant, with 1% force noise and 0.2 µm position noise (2 s at 2 kHz, as tests/
test_model_family.py uses), every model fitted, ranked on a held-out motion. Writes the data and the
comparison into OUT (default /tmp/compare_models) and prints both tables (docs/models.md).

    python benchmarks/compare_models_synthetic.py [OUT]
"""
import sys
from pathlib import Path

import numpy as np

import frictionlab as fl
from frictionlab.io import write_csv
from frictionlab.cli import main as cli

GMS = fl.GMS([2e4, 8e3, 3e3], [0.5, 0.3, 0.2], 60.0, fl.ExponentialStribeck(0.5, 1.4, 2e-3, 1.3))
TRAIN = lambda t: 2e-3 * np.sin(2 * np.pi * 0.5 * t) + 2e-5 * np.sin(2 * np.pi * 3 * t)  # noqa: E731
HELD = lambda t: 1.5e-3 * np.sin(2 * np.pi * 0.8 * t + 0.3) + 3e-5 * np.sin(2 * np.pi * 5 * t + 1)  # noqa: E731


def data(model, seed, x_fn, T=2.0, fs=2000, noise=0.01):
    rng = np.random.default_rng(seed)
    t = np.arange(int(T * fs) + 1) / fs
    x = x_fn(t)
    f = fl.simulate_motion(model, t, x).friction
    return {"t": t, "x": x + rng.normal(0, 2e-7, len(t)), "friction": f + rng.normal(0, noise * np.ptp(f), len(t))}


def run(out: Path):
    for name, true in (("gms", GMS), ("lugre", fl.LuGre.benchmark())):
        d = out / name
        d.mkdir(parents=True, exist_ok=True)
        write_csv(d / "train.csv", data(true, 1, TRAIN))
        write_csv(d / "val.csv", data(true, 2, HELD))
        print(f"## data from the {name} plant\n")
        cli(["compare-models", "--data", str(d / "train.csv"), "--heldout", str(d / "val.csv"), "--out", str(d)])
        print((d / "models.md").read_text())


if __name__ == "__main__":
    run(Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/compare_models"))
