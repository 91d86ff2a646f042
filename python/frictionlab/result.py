"""Result objects: named numpy arrays, ``.plot(ax=None)``, ``.columns()``, ``.to_pandas()``, ``.to_csv()``.

Results hold arrays, so they compare (and hash) by identity, as numpy arrays' containers do;
compare their arrays explicitly.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Optional

import numpy as np

__all__ = ["SimulationResult", "MotionResult", "SwitchLog"]


class Columns:
    """What every result offers once it names its columns (:meth:`columns`): CSV and pandas."""

    def columns(self) -> Dict[str, np.ndarray]:  # pragma: no cover - each result defines its own
        raise NotImplementedError

    def to_csv(self, path) -> Path:
        """Write :meth:`columns` to ``path`` at full precision."""
        return write_csv(path, self.columns())

    def to_pandas(self):
        """The columns as a :class:`pandas.DataFrame` indexed by their first column (needs pandas)."""
        import pandas as pd

        cols = self.columns()
        first = next(iter(cols))
        return pd.DataFrame({k: v for k, v in cols.items() if k != first}, index=pd.Index(cols[first], name=first))


@dataclass(frozen=True, eq=False)
class SwitchLog(Columns):
    """Located regime changes: time [s], block index, kind ("breakaway"/"stick"), v [m/s], F_i [N]."""

    time: np.ndarray
    block: np.ndarray
    kind: np.ndarray
    v: np.ndarray
    force: np.ndarray

    def __len__(self) -> int:
        return len(self.time)

    def columns(self) -> Dict[str, np.ndarray]:
        """time, block, kind, v, force."""
        return {"time": self.time, "block": self.block, "kind": self.kind, "v": self.v, "force": self.force}


@dataclass(frozen=True, eq=False)
class SimulationResult(Columns):
    """An open-loop run of a plant.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample times [s].
    x, v : ndarray, shape (n,)
        Position [m] and velocity [m/s].
    u : ndarray, shape (n,)
        The force applied from each sample time on [N].
    friction : ndarray, shape (n,)
        Total friction F_f [N].
    block_forces : ndarray, shape (N, n)
        Each block's force F_i [N].
    sticking : ndarray of bool, shape (N, n)
        Whether each block sticks.
    breakaway_counts, stick_counts : ndarray, shape (N,)
        Regime changes per block over the run.
    steps : int
        RK4 steps taken.
    switches : SwitchLog
        The first ``log_switches`` located switches (empty unless asked for).
    """

    time: np.ndarray
    x: np.ndarray
    v: np.ndarray
    u: np.ndarray
    friction: np.ndarray
    block_forces: np.ndarray
    sticking: np.ndarray
    breakaway_counts: np.ndarray
    stick_counts: np.ndarray
    steps: int
    switches: SwitchLog
    meta: Dict[str, object] = field(default_factory=dict)

    @classmethod
    def _from_core(cls, d: dict, meta: Optional[dict] = None) -> "SimulationResult":
        log = SwitchLog(np.asarray(d["switch_t"]), np.asarray(d["switch_block"], dtype=int),
                        np.asarray(d["switch_kind"], dtype=object), np.asarray(d["switch_v"]),
                        np.asarray(d["switch_force"]))
        return cls(time=d["t"], x=d["x"], v=d["v"], u=d["u"], friction=d["friction"],
                   block_forces=d["states"].T, sticking=d["flags"].T,
                   breakaway_counts=np.asarray(d["breakaway_counts"]), stick_counts=np.asarray(d["stick_counts"]),
                   steps=int(d["steps"]), switches=log, meta=dict(meta or {}))

    @property
    def blocks(self) -> int:
        """N, the number of elementary blocks."""
        return self.block_forces.shape[0]

    def columns(self) -> Dict[str, np.ndarray]:
        """Every signal by its CSV column name: t, x, v, u, friction, F_1..F_N, stick_1..stick_N."""
        cols = {"t": self.time, "x": self.x, "v": self.v, "u": self.u, "friction": self.friction}
        for i in range(self.blocks):
            cols[f"F_{i + 1}"] = self.block_forces[i]
        for i in range(self.blocks):
            cols[f"stick_{i + 1}"] = self.sticking[i].astype(int)
        return cols

    def plot(self, ax=None):
        """Position, forces and block states against time on three axes (``ax``: three matplotlib axes, or
        None for a new figure); returns the axes."""
        from .plot import plot_simulation

        return plot_simulation(self, ax)


@dataclass(frozen=True, eq=False)
class MotionResult(Columns):
    """Friction under a prescribed motion.

    Attributes
    ----------
    time, x : ndarray, shape (n,)
        The prescribed motion (linear between samples).
    v : ndarray, shape (n,)
        Velocity of the segment ending at each sample (0 at the first).
    friction : ndarray, shape (n,)
    block_forces : ndarray, shape (N, n)
    sticking : ndarray of bool, shape (N, n)
    breakaway_counts, stick_counts : ndarray, shape (N,)
    """

    time: np.ndarray
    x: np.ndarray
    v: np.ndarray
    friction: np.ndarray
    block_forces: np.ndarray
    sticking: np.ndarray
    breakaway_counts: np.ndarray
    stick_counts: np.ndarray

    def columns(self) -> Dict[str, np.ndarray]:
        """t, x, v, friction, F_1..F_N, stick_1..stick_N."""
        cols = {"t": self.time, "x": self.x, "v": self.v, "friction": self.friction}
        cols.update({f"F_{i + 1}": f for i, f in enumerate(self.block_forces)})
        cols.update({f"stick_{i + 1}": s.astype(int) for i, s in enumerate(self.sticking)})
        return cols

    def dissipated_energy(self) -> float:
        """∮ F_f dx by the trapezoidal rule [J]: the work friction takes out of the motion."""
        f, x = self.friction, self.x
        return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x)))

    def plot(self, ax=None):
        """Friction against displacement (the hysteresis loop); returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5, 4), constrained_layout=True)
        ax.plot(self.x * 1e6, self.friction)
        ax.set_xlabel("x [µm]")
        ax.set_ylabel("friction [N]")
        return ax


def write_csv(path, columns: Dict[str, np.ndarray]) -> Path:
    """Write named columns of equal length; floats in shortest round-trip form, integers as such, text as text."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    names = list(columns)
    data = [np.asarray(columns[n]) for n in names]
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in zip(*data):
            w.writerow([_cell(v) for v in row])
    return path


def _cell(v):
    """A CSV cell: a float in shortest round-trip form, an integer as such, anything else as text."""
    if np.issubdtype(type(v), np.floating):
        return repr(float(v))
    if np.issubdtype(type(v), np.integer) or isinstance(v, (bool, np.bool_)):
        return int(v)
    return str(v)
