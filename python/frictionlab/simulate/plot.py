"""Matplotlib figures of results. Imported lazily: nothing here runs unless a plot is asked for."""
from __future__ import annotations

import numpy as np


def plot_simulation(result, ax=None):
    """Three stacked axes: x [µm]; u and friction [N]; each block's state (1 = sticking)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(3, 1, sharex=True, figsize=(7, 6), constrained_layout=True)
    from ..models.axis import UNITS

    units = UNITS[result.meta.get("axis", "linear")]
    ax_x, ax_f, ax_s = ax
    t = result.time
    ax_x.plot(t, result.x * 1e6)
    ax_x.set_ylabel(f"x [µ{units.position}]")
    ax_f.plot(t, result.u, label="u")
    ax_f.plot(t, result.friction, label="friction")
    ax_f.set_ylabel(f"{units.force_name} [{units.force}]")
    ax_f.legend(loc="upper right")
    for i in range(result.blocks):
        ax_s.step(t, result.sticking[i] + 1.5 * i, where="post", label=f"block {i + 1}")
    ax_s.set_yticks([1.5 * i + 0.5 for i in range(result.blocks)], [f"{i + 1}" for i in range(result.blocks)])
    ax_s.set_ylabel("sticking (high)")
    ax_s.set_xlabel("t [s]")
    return np.asarray(ax)
