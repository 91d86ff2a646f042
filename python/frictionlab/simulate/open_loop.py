"""Open-loop simulation of a plant, and friction under prescribed motion."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Union

import numpy as np

from .._convert import array, renamed
from .._core import (DEFAULT_DT_S as CORE_DEFAULT_DT_S, InitialState as CoreInitialState,
                     MAX_RATE_TIMES_STEP as CORE_MAX_RATE_TIMES_STEP, RunOptions,
                     simulate_batch as core_simulate_batch, simulate_callable,
                     simulate_feedback as core_simulate_feedback, simulate_motion as core_simulate_motion,
                     simulate_zoh)
from .._errors import InputError
from ..models.friction import FRICTION_MODELS, Plant, RegisteredModel
from .result import MotionResult, SimulationResult

__all__ = ["simulate", "simulate_motion", "simulate_batch", "simulate_feedback", "ForceProfile", "InitialState",
           "DEFAULT_DT_S"]

#: Default largest integration step [s]: RK4 with located switches gives |x - x_exact| of order
#: 1e-13..1e-12 m on the paper's plant under +-1.2 N profiles (see docs/numerics.md).
DEFAULT_DT_S: float = CORE_DEFAULT_DT_S
MAX_RATE_TIMES_STEP: float = CORE_MAX_RATE_TIMES_STEP




@dataclass(frozen=True, eq=False)
class ForceProfile:
    """A force held constant between samples: ``u[k]`` acts on ``[t[k], t[k+1])``; the run ends at ``t[-1]``.

    Parameters
    ----------
    t : array_like
        Strictly increasing sample times [s].
    u : array_like
        Force at each sample [N] (the last one acts for no time).
    """

    t: np.ndarray
    u: np.ndarray

    def __post_init__(self):
        # its own read-only copies: a profile never changes because the caller's array does
        for name in ("t", "u"):
            arr = np.array(array(name, getattr(self, name)), dtype=float, copy=True)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    def __eq__(self, other) -> bool:
        if not isinstance(other, ForceProfile):
            return NotImplemented
        return np.array_equal(self.t, other.t) and np.array_equal(self.u, other.u)

    def __hash__(self) -> int:
        return hash((self.t.tobytes(), self.u.tobytes()))


@dataclass(frozen=True)
class InitialState:
    """Start of a run: position [m], velocity [m/s] and the friction model's internal states, every
    element in its rest mode (GMS, Maxwell-slip: sticking).

    ``block_forces_n`` (GMS, Maxwell-slip: the element forces [N]) and ``states`` (any model, in its
    own units: LuGre's z [m]) are the same thing; give at most one. A block force above its threshold
    at ``v_m_per_s``, or a bristle deflection beyond its steady maximum, is rejected.
    """

    x_m: float = 0.0
    v_m_per_s: float = 0.0
    block_forces_n: Optional[Sequence[float]] = None
    states: Optional[Sequence[float]] = None

    def __post_init__(self):
        if self.block_forces_n is not None and self.states is not None:
            raise InputError("invalid InitialState: give block_forces_n or states, not both")

    def _states(self):
        z = self.states if self.states is not None else self.block_forces_n
        return None if z is None else [float(f) for f in z]


Force = Union[ForceProfile, Callable[[float], float], float, tuple]


@renamed(t_end="t_end_s", dt="dt_s")
def simulate(plant: Plant, force: Force, *, t_end_s: Optional[float] = None, dt_s: float = DEFAULT_DT_S,
             record_every: int = 1, initial: Optional[InitialState] = None, switching: str = "locate",
             log_switches: int = 0, max_steps: int = 1_000_000_000,
             max_rate_times_step: float = MAX_RATE_TIMES_STEP) -> SimulationResult:
    """Simulate ``m x'' = u - F_f`` under a force input.

    Parameters
    ----------
    plant : Plant
    force : ForceProfile, (t, u) tuple, callable or float
        A zero-order-hold profile (recorded at its own sample times, run ends at its last time);
        a function ``u(t)`` evaluated at the integrator's stage times; or a constant [N].
    t_end_s : float, optional
        End time [s]; required for a function or a constant, not allowed with a profile.
    dt_s : float
        Largest integration step [s]. Switches are located inside steps, so accuracy is
        fourth order in dt across stick-slip transitions.
    record_every : int
        Keep every k-th sample (the last is always kept).
    initial : InitialState, optional
        Default: at rest at x = 0 with every block sticking at F_i = 0.
    switching : {"locate", "step-end"}
        "step-end" checks modes only at step ends, as a naive loop does (first order); for comparison.
    log_switches : int
        Keep a log of the first this-many switches in ``result.switches``.
    max_steps : int
        Refuse a run that would need more RK4 steps than this (a guard against a mistyped time).
    max_rate_times_step : float
        The largest ``|lambda| h`` of a step for a stiff model (the bristle models at speed), lambda its
        fastest rate (default 0.5; in (0, 2.5]). Where this bound, not ``dt_s``, sets the step, it is the
        knob that refines the run. GMS's own integrator ignores it.

    Returns
    -------
    SimulationResult

    Examples
    --------
    >>> import frictionlab as fl
    >>> r = fl.simulate(fl.Plant.paper(), fl.ForceProfile([0.0, 0.05, 0.1], [1.2, -1.2, 0.0]))
    >>> r.time.tolist()
    [0.0, 0.05, 0.1]
    >>> bool(r.sticking[:, 0].all())
    True
    """
    if not isinstance(plant, Plant):
        raise InputError(f"invalid plant = {plant!r:.80}: expected a frictionlab.Plant")
    initial = initial or InitialState()
    options = RunOptions(dt=float(dt_s), record_every=int(record_every), switching=str(switching),
                               log_switches=int(log_switches), max_steps=int(max_steps),
                               max_rate_times_step=float(max_rate_times_step))
    start = CoreInitialState(float(initial.x_m), float(initial.v_m_per_s), initial._states())
    if isinstance(force, tuple) and len(force) == 2:
        force = ForceProfile(*force)
    if isinstance(force, ForceProfile):
        if t_end_s is not None:
            raise InputError("invalid t_end_s: a ForceProfile ends at its last sample time; leave t_end_s out")
        d = simulate_zoh(plant._handle, force.t, force.u, options, start)
    elif callable(force) or isinstance(force, (int, float)):
        if t_end_s is None:
            raise InputError("missing t_end_s: required when the force is a function or a constant")
        fn = force if callable(force) else (lambda _t, c=float(force): c)
        d = simulate_callable(plant._handle, fn, float(t_end_s), options, start)
    else:
        raise InputError(f"invalid force = {force!r:.80}: expected a ForceProfile, (t, u), a function or a number")
    return SimulationResult._from_core(d, {"dt": float(dt_s), "switching": switching, "axis": plant.axis})


@renamed(t_end="t_end_s", dt="dt_s")
def simulate_feedback(plant: Plant, *, kp: float, kv: float = 0.0, ki: float = 0.0, target_m: float = 0.0,
                      target_speed_m_per_s: float = 0.0, t_end_s: float, dt_s: float = DEFAULT_DT_S,
                      record_every: int = 1, max_steps: int = 1_000_000_000) -> SimulationResult:
    """The plant from rest under continuous-time feedback, integrated with it (not sampled):
    ``u = kp (x_d + s t - x) - kv v - ki xi`` with ``xi' = x - x_d - s t`` (x_d = ``target_m``,
    s = ``target_speed_m_per_s``). A PID on a step with s = 0, or a spring ``kp`` pulled at s with
    kv = ki = 0: the experiments of Canudas de Wit et al. (1995). ``result.u`` is the applied force and
    ``result.meta["xi"]`` the integral at each recorded sample.

    Examples
    --------
    >>> import frictionlab as fl
    >>> r = fl.simulate_feedback(fl.Plant(1.0, fl.LuGre.benchmark()), kp=2.0, target_speed_m_per_s=0.1, t_end_s=1.0)
    >>> bool(abs(r.u[-1] - 2.0 * (0.1 - r.x[-1])) < 1e-12)
    True
    """
    if not isinstance(plant, Plant):
        raise InputError(f"invalid plant = {plant!r:.80}: expected a frictionlab.Plant")
    options = RunOptions(dt=float(dt_s), record_every=int(record_every), max_steps=int(max_steps))
    d = core_simulate_feedback(plant._handle, kp=float(kp), kv=float(kv), ki=float(ki), target_m=float(target_m),
                                target_speed_m_per_s=float(target_speed_m_per_s), t_end=float(t_end_s), options=options)
    return SimulationResult._from_core(d, {"dt": float(dt_s), "xi": d["xi"], "axis": plant.axis})


def simulate_motion(friction, t, x, *, initial_block_forces: Optional[Sequence[float]] = None,
                    initial_states: Optional[Sequence[float]] = None,
                    max_rate_times_step: Optional[float] = None) -> MotionResult:
    """Friction of ``friction`` (any model) under the prescribed motion ``x(t)``, linear between samples.

    The velocity is constant on each segment, where GMS, Maxwell-slip, LuGre and Dahl have
    closed-form solutions: the result is exact for that motion (no integration error). The
    elasto-plastic model is exact in its elastic and plastic zones and integrated by RK4 in its blend
    (between z_ba and z_max), in sub-steps of at most ``max_rate_times_step`` over the bristle's fastest
    rate there (default 0.05: the force to about 1e-10 of its scale; the knob a convergence study
    varies, in (0, 2.5]; the exact models ignore it). This is how friction is characterised on a rig:
    presliding hysteresis, Stribeck curves from constant-velocity sweeps. ``initial_block_forces``
    (GMS, Maxwell-slip) and ``initial_states`` are the same; give one.

    Examples
    --------
    >>> import numpy as np, frictionlab as fl
    >>> t = np.linspace(0, 0.1, 101); x = 1e-3 * t          # 1 mm/s
    >>> r = fl.simulate_motion(fl.GMS.paper(), t, x)
    >>> bool(r.sticking[:, -1].any())
    False
    """
    if not isinstance(friction, RegisteredModel):
        raise TypeError(f"invalid friction = {friction!r:.80}: expected one of "
                        f"{', '.join(c.__name__ for c in FRICTION_MODELS)} (or a WithTerms of one)")
    if initial_block_forces is not None and initial_states is not None:
        raise InputError("invalid initial state: give initial_block_forces or initial_states, not both")
    if initial_block_forces is not None and friction.kind not in ("gms", "maxwell-slip"):
        import warnings

        warnings.warn(f"initial_block_forces names a GMS or Maxwell-slip model's element forces; a {friction.kind} "
                      f"model has states: use initial_states", DeprecationWarning, stacklevel=2)
    t, x = array("t", t), array("x", x)
    z0 = initial_states if initial_states is not None else initial_block_forces
    f0 = None if z0 is None else [float(f) for f in z0]
    rate_step = None if max_rate_times_step is None else float(max_rate_times_step)
    d = core_simulate_motion(friction._handle, t, x, forces0=f0, max_rate_times_step=rate_step)
    return MotionResult(time=t, x=x, v=d["v"], friction=d["friction"],
                        states=d["states"].T, flags=d["flags"].T,
                        breakaway_counts=np.asarray(d["breakaway_counts"]), stick_counts=np.asarray(d["stick_counts"]),
                        state_names=tuple(d["state_names"]), flag_names=tuple(d["flag_names"]))


@renamed(dt="dt_s")
def simulate_batch(plants, profiles, *, dt_s: float = DEFAULT_DT_S, record_every: int = 1, progress: bool = False,
                   max_steps: int = 1_000_000_000):
    """Many open-loop runs in parallel (all cores, without the GIL): one per (plant, profile) pair.

    Parameters
    ----------
    plants : Plant or sequence of Plant
    profiles : ForceProfile, (t, u) or sequence of them
        A single plant or profile is used for every scenario (a parameter sweep, or a set of inputs).
    dt_s, record_every, max_steps
        As in :func:`simulate`. Memory is what is recorded: decimate long runs with ``record_every``.
    progress : bool
        Show a progress bar (updated about every 5% of the batch).

    Returns
    -------
    list of SimulationResult, in the order of the scenarios.

    Examples
    --------
    >>> import frictionlab as fl
    >>> plants = [fl.Plant(m, fl.GMS.paper()) for m in (0.5, 1.0, 2.0)]
    >>> rs = fl.simulate_batch(plants, fl.ForceProfile([0, 0.1], [1.2, 0.0]))
    >>> [round(float(r.x[-1]) * 1e3, 3) for r in rs][1] == round(float(fl.simulate(plants[1], ([0, 0.1], [1.2, 0.0])).x[-1]) * 1e3, 3)
    True
    """
    single_plant = isinstance(plants, Plant)
    single_profile = isinstance(profiles, ForceProfile) or (isinstance(profiles, tuple) and len(profiles) == 2
                                                             and not isinstance(profiles[0], (ForceProfile, tuple)))
    plants = [plants] if single_plant else list(plants)
    profiles = [profiles] if single_profile else list(profiles)
    profiles = [p if isinstance(p, ForceProfile) else ForceProfile(*p) for p in profiles]
    n = max(len(plants), len(profiles))
    if len(plants) == 1:
        plants = plants * n
    if len(profiles) == 1:
        profiles = profiles * n
    for i, p in enumerate(plants):
        if not isinstance(p, Plant):
            raise InputError(f"invalid plants[{i}] = {p!r:.60}: expected a frictionlab.Plant")
    bar = cb = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=n, desc="batch", unit="run", leave=False)

        def cb(done, total):
            bar.update(done - bar.n)
    try:
        ds = core_simulate_batch([p._handle for p in plants], [(list(map(float, f.t)), list(map(float, f.u)))
                                                                for f in profiles],
                                  RunOptions(dt=float(dt_s), record_every=int(record_every), max_steps=int(max_steps)),
                                  progress=cb)
    finally:
        if bar is not None:
            bar.close()
    return [SimulationResult._from_core(d, {"dt": float(dt_s), "axis": p.axis}) for d, p in zip(ds, plants)]
