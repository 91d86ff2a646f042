"""A demonstration run: the paper's plant under a force profile, and a presliding hysteresis loop."""
from __future__ import annotations
from ..io.table import write_csv
from ..models.friction import GMS, Plant
from ..simulate.open_loop import ForceProfile, simulate, simulate_motion

from pathlib import Path
from typing import Iterator

import numpy as np


def run_demo(out: Path) -> Iterator[str]:
    """Writes ``demo_force.png/.csv`` and ``demo_hysteresis.png/.csv`` into ``out``; yields progress lines."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt


    out.mkdir(parents=True, exist_ok=True)
    levels = [1.2, -1.1, 0.9, 1.2, -1.2, 0.3, -0.8, 1.15, -1.05, 0.0]
    t_rows = np.arange(len(levels) + 1) * 0.03
    # record every 1 ms inside each held level
    t = np.round(np.arange(0, t_rows[-1] + 1e-12, 1e-3), 12)
    u = np.asarray(levels + [0.0])[np.minimum(np.searchsorted(t_rows, t, side="right") - 1, len(levels))]
    r = simulate(Plant.paper(), ForceProfile(t, u))
    r.to_csv(out / "demo_force.csv")
    axes = r.plot()
    axes[0].set_title("paper plant (46)-(47) under a force profile")
    axes[0].figure.savefig(out / "demo_force.png", dpi=120)
    plt.close(axes[0].figure)
    yield f"wrote {out / 'demo_force.png'}: {int(r.breakaway_counts.sum())} breakaways, {r.steps} steps"

    a = 60e-6
    turns = [0.0, a, -a, a / 3, -a / 3, a / 3, -a, a]
    xs = np.concatenate([np.linspace(p, q, 400, endpoint=False) for p, q in zip(turns[:-1], turns[1:])] + [[turns[-1]]])
    ts = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(xs)) / 1e-4)])
    m = simulate_motion(GMS.paper(), ts, xs)
    write_csv(out / "demo_hysteresis.csv", {"t": ts, "x": xs, "friction": m.friction}, numbers="shortest")
    ax = m.plot()
    ax.set_title("presliding hysteresis at 0.1 mm/s (inner loop closes)")
    ax.figure.savefig(out / "demo_hysteresis.png", dpi=120)
    plt.close(ax.figure)
    yield f"wrote {out / 'demo_hysteresis.png'}: dissipated {m.dissipated_energy():.3e} J over the path"
