"""Result objects: named numpy arrays, ``.plot(ax=None)``, ``.columns()``, ``.to_pandas()``, ``.to_csv()``.

Results hold arrays, so they compare (and hash) by identity, as numpy arrays' containers do;
compare their arrays explicitly.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Optional, Tuple

import numpy as np

from .._errors import InputError
from ..io.table import write_csv
from ..models.axis import UNITS
from .plot import plot_simulation

__all__ = ["SimulationResult", "MotionResult", "SwitchLog", "TrackingResult"]


class Columns:
    """What every result offers once it names its columns (:meth:`columns`): CSV and pandas."""

    def columns(self) -> Dict[str, np.ndarray]:  # pragma: no cover - each result defines its own
        raise NotImplementedError

    def to_csv(self, path) -> Path:
        """Write :meth:`columns` to ``path`` at full precision."""
        return write_csv(path, self.columns(), numbers="shortest")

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
        """t, block, kind, v, force (times are ``t`` in every CSV)."""
        return {"t": self.time, "block": self.block, "kind": self.kind, "v": self.v, "force": self.force}


def _named_rows(names: Tuple[str, ...], prefixes: Tuple[str, ...], what: str) -> slice:
    """The rows among ``names`` that start with one of ``prefixes`` (GMS's and Maxwell-slip's ``F_i``,
    ``stick_i``; the static model's ``stuck``), as a slice (they come first, so the rows stay a view).
    Where there are rows but none of them is named so, all of them, with a DeprecationWarning: the GMS
    words once stood for any model's states and flags."""
    rows = [i for i, n in enumerate(names) if n.startswith(prefixes)]
    if names and not rows:
        import warnings

        warnings.warn(f"{what} is a GMS or Maxwell-slip word; this model's rows are {', '.join(names)}: use .states, "
                      f".flags and their names", DeprecationWarning, stacklevel=4)
        return slice(None)
    return slice(rows[0], rows[-1] + 1) if rows else slice(0, 0)


class _ElementWords:
    """The GMS words on a result (``block_forces``, ``sticking``, ``blocks``): for a GMS or Maxwell-slip
    model its element forces and stick flags (the static model: its stuck flag); for another model its
    states and flags with a DeprecationWarning (they once stood for them). The generic names are
    ``states`` and ``flags``."""

    @property
    def block_forces(self) -> np.ndarray:
        """The element forces F_i [N] (GMS, Maxwell-slip): the rows of ``states`` named ``F_i``."""
        return self.states[_named_rows(self.state_names, ("F_",), "block_forces")]

    @property
    def sticking(self) -> np.ndarray:
        """Whether each element sticks (GMS, Maxwell-slip; the static model: whether it is stuck)."""
        return self.flags[_named_rows(self.flag_names, ("stick", "stuck"), "sticking")]

    @property
    def blocks(self) -> int:
        """N, the number of elements (GMS, Maxwell-slip)."""
        return len(self.block_forces)


@dataclass(frozen=True, eq=False)
class SimulationResult(_ElementWords, Columns):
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
    states : ndarray, shape (N, n)
        The friction model's internal states, one row each, named by ``state_names``: the element
        forces F_i [N] of GMS and Maxwell-slip, the bristle deflection z [m] of LuGre, Dahl and the
        elasto-plastic model (and ``terms_x``, ``terms_t`` of a model with terms).
    flags : ndarray of bool, shape (M, n)
        Each element's mode flag, named by ``flag_names``: whether a GMS or Maxwell-slip element sticks;
        for a bristle model, whether it moves in the positive direction.
    block_forces, sticking, blocks
        GMS and Maxwell-slip: the element forces, their stick flags and their count (the old names,
        kept; on another model's result they warn and give ``states``/``flags``).
    breakaway_counts, stick_counts : ndarray, shape (N,)
        Regime changes per element over the run (a bristle model counts its reversals as sticks).
    steps : int
        RK4 steps taken.
    switches : SwitchLog
        The first ``log_switches`` located switches (empty unless asked for).
    state_names, flag_names : tuple of str
        The states' and flags' names, as the CSV columns have them (``F_1``…, ``stick_1``…; ``z``,
        ``moving_positive``).
    """

    time: np.ndarray
    x: np.ndarray
    v: np.ndarray
    u: np.ndarray
    friction: np.ndarray
    states: np.ndarray
    flags: np.ndarray
    breakaway_counts: np.ndarray
    stick_counts: np.ndarray
    steps: int
    switches: SwitchLog
    meta: Dict[str, object] = field(default_factory=dict)
    state_names: Tuple[str, ...] = ()
    flag_names: Tuple[str, ...] = ()

    @classmethod
    def _from_core(cls, d: dict, meta: Optional[dict] = None) -> "SimulationResult":
        log = SwitchLog(np.asarray(d["switch_t"]), np.asarray(d["switch_block"], dtype=int),
                        np.asarray(d["switch_kind"], dtype=object), np.asarray(d["switch_v"]),
                        np.asarray(d["switch_force"]))
        return cls(time=d["t"], x=d["x"], v=d["v"], u=d["u"], friction=d["friction"],
                   states=d["states"].T, flags=d["flags"].T,
                   breakaway_counts=np.asarray(d["breakaway_counts"]), stick_counts=np.asarray(d["stick_counts"]),
                   steps=int(d["steps"]), switches=log, meta=dict(meta or {}),
                   state_names=tuple(d["state_names"]), flag_names=tuple(d["flag_names"]))

    def columns(self) -> Dict[str, np.ndarray]:
        """Every signal by its CSV column name: t, x, v, u, friction, then the model's states and flags
        (GMS, Maxwell-slip: F_1..F_N, stick_1..stick_N; LuGre, Dahl, elasto-plastic: z, moving_positive)."""
        cols = {"t": self.time, "x": self.x, "v": self.v, "u": self.u, "friction": self.friction}
        cols.update(zip(self.state_names, self.states))
        cols.update((n, f.astype(int)) for n, f in zip(self.flag_names, self.flags))
        return cols

    def plot(self, ax=None):
        """Position, forces and block states against time on three axes (``ax``: three matplotlib axes, or
        None for a new figure); returns the axes."""

        return plot_simulation(self, ax)


@dataclass(frozen=True, eq=False)
class MotionResult(_ElementWords, Columns):
    """Friction under a prescribed motion.

    Attributes
    ----------
    time, x : ndarray, shape (n,)
        The prescribed motion (linear between samples).
    v : ndarray, shape (n,)
        Velocity of the segment ending at each sample (0 at the first).
    friction : ndarray, shape (n,)
    states, flags : ndarray
        The model's states and mode flags, one row each, named by ``state_names`` and ``flag_names``
        (``block_forces``, ``sticking``: GMS's and Maxwell-slip's old names, as on
        :class:`SimulationResult`).
    breakaway_counts, stick_counts : ndarray, shape (N,)
    """

    time: np.ndarray
    x: np.ndarray
    v: np.ndarray
    friction: np.ndarray
    states: np.ndarray
    flags: np.ndarray
    breakaway_counts: np.ndarray
    stick_counts: np.ndarray
    state_names: Tuple[str, ...] = ()
    flag_names: Tuple[str, ...] = ()

    def columns(self) -> Dict[str, np.ndarray]:
        """t, x, v, friction, then the model's states and flags by their names."""
        cols = {"t": self.time, "x": self.x, "v": self.v, "friction": self.friction}
        cols.update(zip(self.state_names, self.states))
        cols.update((n, f.astype(int)) for n, f in zip(self.flag_names, self.flags))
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


#: What each controller term is (the core's term names): ``feedback`` on the tracking error,
#: ``feedforward`` of the reference's inertia (m ẍ_d), ``compensation`` what a compensator adds for
#: friction (its model's or its estimate's force, a position map's cogging, a disturbance observer's
#: estimate, a robust term).
TERM_ROLES = {"p": "feedback", "i": "feedback", "d": "feedback", "feedback": "feedback",
              "feedforward": "feedforward", "friction": "compensation", "disturbance": "compensation",
              "robust": "compensation"}


@dataclass(frozen=True, eq=False)
class TrackingResult(Columns):
    """A closed-loop run (compared by identity, as every result is).

    Attributes
    ----------
    time, x_ref, v_ref, x, v, u, friction : ndarray, shape (n,)
        ``x``, ``v``: the plant's true motion; ``u``: the force the plant felt [N].
    x_measured, v_measured : ndarray, shape (n,)
        What the controller measured (:class:`Sensing`).
    u_command : ndarray, shape (n,)
        What the controller commanded, before :class:`Actuation` [N].
    error : ndarray
        ``x_ref - x`` [m].
    terms : dict of ndarray
        Each control term's contribution to u [N]; ``u_feedback``, ``u_feedforward`` and
        ``u_compensation`` sum them by role (:data:`TERM_ROLES`): the command split into what the
        feedback, the reference's inertia and the friction compensation contribute.
    estimates : dict of ndarray
        The adaptive model-based compensator: ``mass_estimate_kg``, ``level_plus``, ``level_minus``,
        ``offset_n``. The adaptive one: ``beta_1..n``, ``k_1..N``, ``m``, ``delta``, ``est_stick_i`` (the estimator's
        own block states), and with the true model known ``V`` (eq. 32) and ``model_error`` (δ, eq. 22).
    final_estimates : dict or None
        Adaptive only: the learned estimates, to continue from (``AdaptiveGMS(estimates=...)``).
    plant_states, plant_flags : ndarray
        The plant's friction states and mode flags, one row each, named by ``state_names`` and
        ``flag_names`` (``plant_block_forces``, ``plant_sticking``: GMS's and Maxwell-slip's old names).
    delta_bound_n : float or None
        Δ used in V: the largest |δ| seen in the run (the tightest bound (24) holds with).
    plant_steps : int or None
        RK4 steps the plant took (at least one per sample, more with ``dt < sample_s`` and at
        located switches).
    a_ref : ndarray or None
        The reference's acceleration at each sample (what the controller was given with x_ref and v_ref).
    """

    time: np.ndarray
    x_ref: np.ndarray
    v_ref: np.ndarray
    x: np.ndarray
    v: np.ndarray
    u: np.ndarray
    friction: np.ndarray
    terms: Dict[str, np.ndarray]
    estimates: Dict[str, np.ndarray]
    final_estimates: Optional[dict]
    plant_states: np.ndarray
    plant_flags: np.ndarray
    x_measured: np.ndarray
    v_measured: np.ndarray
    u_command: np.ndarray
    delta_bound_n: Optional[float] = None
    plant_steps: Optional[int] = None
    a_ref: Optional[np.ndarray] = None
    #: "linear" or "rotary" (the plant's): the units of the plots' labels
    axis: str = "linear"
    state_names: Tuple[str, ...] = ()
    flag_names: Tuple[str, ...] = ()

    @property
    def plant_block_forces(self) -> np.ndarray:
        """The plant's element forces F_i [N] (GMS, Maxwell-slip): the rows of ``plant_states`` named ``F_i``."""
        return self.plant_states[_named_rows(self.state_names, ("F_",), "plant_block_forces")]

    @property
    def plant_sticking(self) -> np.ndarray:
        """Whether each of the plant's elements sticks (GMS, Maxwell-slip): ``plant_flags``."""
        return self.plant_flags[_named_rows(self.flag_names, ("stick", "stuck"), "plant_sticking")]

    def _role(self, role: str) -> np.ndarray:
        out = np.zeros_like(self.u_command)
        for k, v in self.terms.items():
            if TERM_ROLES.get(k) == role:
                out = out + v
        return out

    @property
    def u_feedback(self) -> np.ndarray:
        """What the feedback on the tracking error commanded [N] (the P, I, D terms, a sliding surface's)."""
        return self._role("feedback")

    @property
    def u_feedforward(self) -> np.ndarray:
        """The reference's inertia, m ẍ_d [N]."""
        return self._role("feedforward")

    @property
    def u_compensation(self) -> np.ndarray:
        """What the compensator adds for friction [N]: its model's force (with a map's cogging), a
        disturbance estimate, a robust term. ``u_command = u_feedback + u_feedforward +
        u_compensation``."""
        return self._role("compensation")

    @property
    def error(self) -> np.ndarray:
        """Tracking error ``x_ref - x`` [m]."""
        return self.x_ref - self.x

    def rms(self, start_s: Optional[float] = None, stop_s: Optional[float] = None) -> float:
        """RMS tracking error [m] over the samples at times ``start_s <= t < stop_s`` [s] (default: from
        the first sample; through the last).

        >>> import numpy as np, frictionlab as fl
        >>> r = fl.track(fl.Plant.paper(), fl.PID.paper_pd(), fl.Step(1e-4), t_end_s=0.5)
        >>> bool(r.rms(0.25) == np.sqrt(np.mean(r.error[r.time >= 0.25] ** 2)))
        True

        PD keeps an error on a step where friction holds the mass, at most F_S / k_P = 1.05 / 4e4 m:

        >>> bool(0.0 < r.rms(0.25) < 1.05 / 4e4)
        True
        """
        return rms_between(self.time, self.error, start_s, stop_s)

    def rms_second_half(self) -> float:
        """RMS tracking error over the second half of the run's duration [m]."""
        return self.rms(0.5 * (self.time[0] + self.time[-1]))

    def columns(self) -> Dict[str, np.ndarray]:
        """t, x_ref, x, u, friction, the command split by role (``u_feedback``, ``u_feedforward``,
        ``u_compensation``), the estimates and V (adaptive), what the controller measured and commanded
        where it differs from the truth, then the plant's states and flags by their names."""
        cols = {"t": self.time, "x_ref": self.x_ref, "x": self.x, "u": self.u, "friction": self.friction}
        if self.terms:
            cols.update(u_feedback=self.u_feedback, u_feedforward=self.u_feedforward,
                        u_compensation=self.u_compensation)
        for k in sorted(k for k in self.estimates if k.startswith("beta_")):
            cols[k] = self.estimates[k]
        for k in sorted(k for k in self.estimates if k.startswith("k_")):
            cols[k] = self.estimates[k]
        for k in ("m", "delta", "V"):
            if k in self.estimates:
                cols[k] = self.estimates[k]
        # what the controller saw and commanded, where sensing or actuation made it differ
        for k, truth in (("x_measured", self.x), ("v_measured", self.v), ("u_command", self.u)):
            if not np.array_equal(getattr(self, k), truth):
                cols[k] = getattr(self, k)
        cols.update((f"plant_{n}", z) for n, z in zip(self.state_names, self.plant_states))
        cols.update((f"plant_{n}", f.astype(int)) for n, f in zip(self.flag_names, self.plant_flags))
        return cols

    def plot(self, ax=None):
        """Reference and position, and the error [µm], on two axes (``ax``: two matplotlib axes, or None
        for a new figure); returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(2, 1, sharex=True, figsize=(7, 5), constrained_layout=True)
        axes = ax
        p = UNITS[self.axis].position
        axes[0].plot(self.time, self.x_ref * 1e3, "k--", label="x_ref")
        axes[0].plot(self.time, self.x * 1e3, label="x")
        axes[0].set_ylabel(f"position [m{p}]")
        axes[0].legend()
        axes[1].plot(self.time, self.error * 1e6)
        axes[1].set_ylabel(f"error [µ{p}]")
        axes[1].set_xlabel("t [s]")
        return axes


def rms_between(time: np.ndarray, e: np.ndarray, start_s: Optional[float], stop_s: Optional[float]) -> float:
    """RMS of ``e`` over the samples with ``start_s <= time < stop_s``; a sample within 1e-9 of a
    sample spacing of a bound counts as on it (times are sums of sample periods)."""
    n = len(time)
    tol = 1e-9 * (time[-1] - time[0]) / max(n - 1, 1)
    lo = 0 if start_s is None else int(np.searchsorted(time, float(start_s) - tol, "left"))
    hi = n if stop_s is None else int(np.searchsorted(time, float(stop_s) - tol, "left"))
    if hi <= lo:
        raise InputError(f"invalid rms interval [{start_s}, {stop_s}) s: it holds no sample of the run "
                         f"({time[0]:g} to {time[-1]:g} s)")
    return float(np.sqrt(np.mean(e[lo:hi] ** 2)))
