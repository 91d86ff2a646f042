"""Controllers and references for closed-loop tracking, and :func:`track` to run them.

The paper's controllers: PD (49), PID (50), the robust adaptive GMS compensator (18)-(31),
and the oracle compensator (true friction; a yardstick, not a realisable controller).
Every default the paper leaves open is documented in docs/paper-notes.md.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
import inspect
from typing import Dict, Literal, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._errors import InputError, SaturationWarning, SimulationError, StabilityWarning
from .loop import Actuation, Sensing, sampled_loop_poles
from .models import FRICTION_MODELS, GMS, ExponentialStribeck, FrictionModel, LuGre, Plant
from .result import TrackingResult
from .stribeck_fit import PAPER_FIT_INTERVAL_M_PER_S, fit_polynomial

__all__ = ["PID", "Oracle", "ModelBased", "LuGreObserver", "AdaptiveGMS", "Step", "RandomSteps", "Ramp", "Triangle", "Multisine", "SpeedSweep", "Recorded",
           "TrackingResult", "track", "adapt_first", "adapt_in_stages", "AdaptationStage", "PAPER_ADAPTATION",
           "DEFAULT_SAMPLE_S"]

#: Controller sample period [s]: 10 kHz (docs/paper-notes.md: 5e-5 and 1e-5 change the results little).
DEFAULT_SAMPLE_S: float = _core.DEFAULT_SAMPLE_S


@dataclass(frozen=True)
class PID:
    """``u = kp e + ki ∫e dt + kd ė``, e = x_d - x. ``ki = 0`` is PD.

    ``integral_limit_n`` clamps ``|ki ∫e|`` (anti-windup); None (default, as in the paper) disables it.
    """

    kp: float
    ki: float
    kd: float
    integral_limit_n: Optional[float] = None

    @classmethod
    def paper_pd(cls) -> "PID":
        """Eq. (49): k_P = 4e4, k_D = 200."""
        return cls(kp=4e4, ki=0.0, kd=200.0)

    @classmethod
    def paper_pid(cls) -> "PID":
        """Eq. (50): k_P = 4e4, k_I = 4e5, k_D = 200."""
        return cls(kp=4e4, ki=4e5, kd=200.0)

    def __post_init__(self):
        self._core(None)  # validates now, not when a run starts

    def _core(self, plant: Optional[Plant]) -> "_core.Pid":
        return _core.Pid(float(self.kp), float(self.ki), float(self.kd),
                         None if self.integral_limit_n is None else float(self.integral_limit_n))


@dataclass(frozen=True)
class Oracle:
    """Eq. (20) with the plant's true friction and mass (no robust term): a yardstick."""

    kappa: float = 200.0

    def __post_init__(self):
        _core.Oracle(1.0, float(self.kappa))  # validates κ now; the mass is the plant's

    def _core(self, plant: Plant) -> "_core.Oracle":
        return _core.Oracle(plant.mass_kg, float(self.kappa))


@dataclass(frozen=True)
class ModelBased:
    """Eq. (20)'s feedback with a known mass, an optional integral, and the friction of an identified
    dynamic model integrated inside the controller:
    ``u = m (ẍ_d + κ ė₁) + κ e₂ + e₁ + k_I ∫e₁ + F̂`` (the oracle's and the adaptive compensator's
    feedback, so the three differ only in F̂).

    ``drive`` says which motion the model's states follow: ``"desired"`` (feedforward: no sensor noise
    or delay; F̂ read at the middle of the coming sample), ``"measured"`` (the measured displacement
    over the last sample), or ``"both"`` (states from the measured motion, F̂ predicted half a sample
    ahead along the desired velocity). :meth:`from_params` builds one from a parameter file, such as
    ``frictionlab identify`` writes (its ``mass_kg`` included).
    """

    friction: FrictionModel
    mass_kg: float = 1.0
    kappa: float = 200.0
    ki_n_per_m_s: float = 0.0
    drive: str = "desired"
    _handle: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.friction, FRICTION_MODELS):
            raise InputError(f"invalid friction = {self.friction!r:.60}: expected one of "
                             f"{', '.join(c.__name__ for c in FRICTION_MODELS)}")
        object.__setattr__(self, "_handle", _core.ModelBased(
            self.friction._handle, mass_kg=float(self.mass_kg), kappa=float(self.kappa),
            ki_n_per_m_s=float(self.ki_n_per_m_s), drive=str(self.drive)))

    @classmethod
    def from_plant(cls, plant: Plant, **kw) -> "ModelBased":
        """The compensator with a plant's friction and mass (a plant's true ones: the best case); ``kw``
        sets the other fields."""
        return cls(**{"friction": plant.friction, "mass_kg": plant.mass_kg, **kw})

    @classmethod
    def from_params(cls, path, **kw) -> "ModelBased":
        """The compensator with the friction and mass of a parameter file (``.toml`` or ``.json``)."""
        from .io import load_plant

        return cls.from_plant(load_plant(path), **kw)

    def _core(self, plant: Plant) -> "_core.ModelBased":
        return self._handle


@dataclass(frozen=True)
class LuGreObserver:
    """The observer-based compensator of Canudas de Wit, Olsson, Åström & Lischinsky (1995, Section V):
    ``dz^/dt = v - sigma0 |v| z^ / g(v) - k e`` driven by the measured velocity and corrected by the
    position error ``e = x - x_d``; ``F^ = sigma0 z^ + sigma1 dz^/dt + sigma2 v`` is added to the
    feedback of eq. (20) (the one every compensator here uses, so they differ only in their friction
    term). ``observer_gain_per_s`` is k [1/s]; 0 runs the model open loop on the measured velocity.

    Examples
    --------
    >>> import frictionlab as fl
    >>> plant = fl.Plant(1.0, fl.LuGre.benchmark())
    >>> r = fl.track(plant, fl.LuGreObserver(plant.friction), fl.Triangle(), t_end=1.0)
    >>> bool(r.rms() < 1e-7)
    True
    """

    friction: LuGre
    mass_kg: float = 1.0
    kappa: float = 200.0
    observer_gain_per_s: float = 1000.0
    _handle: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.friction, LuGre):
            raise InputError(f"invalid friction = {self.friction!r:.60}: the LuGre observer runs a frictionlab.LuGre")
        object.__setattr__(self, "_handle", _core.LuGreObserver(
            self.friction._handle, mass_kg=float(self.mass_kg), kappa=float(self.kappa),
            observer_gain_per_s=float(self.observer_gain_per_s)))

    @classmethod
    def from_plant(cls, plant: Plant, **kw) -> "LuGreObserver":
        """The compensator with a LuGre plant's own model and mass; ``kw`` sets the other fields."""
        return cls(**{"friction": plant.friction, "mass_kg": plant.mass_kg, **kw})

    def _core(self, plant: Plant) -> "_core.LuGreObserver":
        return self._handle


#: The adaptive compensator's design fields and their defaults, in order, as the core holds them
#: (``AdaptiveGmsDesign::paper()``): the class below takes its fields and defaults from here.
_DESIGN: Dict[str, object] = dict(_core.adaptive_design_defaults())


def _keyword_only_after(n: int):
    """A dataclass whose fields past the first ``n`` are keyword-only (``kw_only`` is Python 3.10+)."""
    def wrap(cls):
        init = cls.__init__

        def __init__(self, *args, **kwargs):
            if len(args) > n:
                raise TypeError(f"{cls.__name__}() takes at most {n} positional arguments ({', '.join(list(_DESIGN)[:n])}); "
                                f"the other {len(cls.__dataclass_fields__) - n - 1} fields are keyword-only")
            init(self, *args, **kwargs)

        __init__.__doc__ = init.__doc__
        __init__.__signature__ = inspect.signature(init)
        cls.__init__ = __init__
        return cls
    return wrap


@_keyword_only_after(2)
@dataclass(frozen=True)
class AdaptiveGMS:
    """The robust adaptive GMS compensator, eqs. (18)-(31).

    Gains are given normalised (docs/paper-notes.md). The slip part of Γ_θ, per block, is
    ``gamma_slip · D G⁻¹ D`` ("whitened", default) with G the Gram matrix of the monomials
    ``(|v|/speed_ref)^(j-1)`` on Ω and ``D = diag(speed_ref^-(j-1))`` (``speed_ref`` = the top of Ω), so
    every direction of β adapts at about ``gamma_slip/κ`` per second of slipping; or
    ``gamma_slip · D²`` ("diagonal"). The stick part is ``gamma_stick / deflection_ref_m^2``.

    The robust gain ``g(t) = min(robust_a + robust_b t, robust_gain_max)`` is further capped so that the
    loop's velocity-feedback gain near e_2 = 0, ``κ(1 + m̂) + Δ̂ η_Δ g``, stays below
    ``robust_slope_ratio · m̂ / T_s``: the sampled loop's stability limit is 2 m/T_s without delay, 1
    with one sample of delay, 0.618 with two (docs/paper-notes.md, "Long-run stability").
    ``robust_slope_ratio = inf`` is the paper's uncapped law.
    σ_θ is set so that the fastest leakage ``σ_θ max Γ`` equals ``theta_leak_per_s``.

    After every update the estimates are projected onto a known set (docs/paper-notes.md, "Long-run
    stability"): m̂ in ``mass_range_kg``, Δ̂ ≤ ``delta_max_n``, 0 ≤ k̂_i ≤ ``stiffness_max_n_per_m``,
    and each block's slip parameters in the ball of Γ_slip⁻¹ whose radius makes the block's RMS slip
    force over Ω at most ``slip_force_max_n`` (whitened Γ_slip). Any bound may be ``inf``; the initial
    estimates must lie in the set.

    ``u_max_n``: the drive's force limit as the compensator knows it (inf or None: unlimited). While the
    command exceeds it the adaptive laws pause, since the error a clipped command leaves is the
    missing force's and learning from it winds the estimates up. Give it the same limit as the
    loop's ``Actuation(u_max_n=...)``; :func:`track` warns when a limited actuator meets a compensator
    that does not know the limit.

    ``stick_regressor``: what k̂_i multiplies while block i sticks. ``"displacement"`` (default): the
    displacement since it stuck (eq. 14 literally), added to the force it stuck with; ``"deflection"``:
    an estimated deflection ``F̂(t_s)/k̂ + ∫ẋ``, whose gradient is biased (docs/paper-notes.md).

    ``estimates`` (a dict from a previous run's ``final_estimates``) starts from learned values.
    """

    blocks: int = _DESIGN["blocks"]
    order: int = _DESIGN["order"]
    kappa: float = _DESIGN["kappa"]
    eta_delta: float = _DESIGN["eta_delta"]
    robust_a: float = _DESIGN["robust_a"]
    robust_b: float = _DESIGN["robust_b"]
    robust_gain_max: float = _DESIGN["robust_gain_max"]
    robust_slope_ratio: float = _DESIGN["robust_slope_ratio"]
    gamma_m: float = _DESIGN["gamma_m"]
    sigma_m: float = _DESIGN["sigma_m"]
    gamma_delta: float = _DESIGN["gamma_delta"]
    sigma_delta: float = _DESIGN["sigma_delta"]
    gamma_slip: float = _DESIGN["gamma_slip"]
    gamma_slip_shape: Literal["whitened", "diagonal"] = _DESIGN["gamma_slip_shape"]
    gamma_stick: float = _DESIGN["gamma_stick"]
    deflection_ref_m: float = _DESIGN["deflection_ref_m"]
    theta_leak_per_s: float = _DESIGN["theta_leak_per_s"]
    speed_interval_m_per_s: Tuple[float, float] = _DESIGN["speed_interval_m_per_s"]
    stick_regressor: Literal["displacement", "deflection"] = _DESIGN["stick_regressor"]
    mass_range_kg: Tuple[float, float] = _DESIGN["mass_range_kg"]
    delta_max_n: float = _DESIGN["delta_max_n"]
    stiffness_max_n_per_m: float = _DESIGN["stiffness_max_n_per_m"]
    slip_force_max_n: float = _DESIGN["slip_force_max_n"]
    u_max_n: Optional[float] = _DESIGN["u_max_n"]
    initial_mass_kg: float = _DESIGN["initial_mass_kg"]
    initial_delta_n: float = _DESIGN["initial_delta_n"]
    initial_stiffness_n_per_m: Tuple[float, ...] = _DESIGN["initial_stiffness_n_per_m"]
    initial_beta: Tuple[float, ...] = _DESIGN["initial_beta"]
    estimates: Optional[dict] = field(default=None, compare=False)
    _handle: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        # the core derives Γ_slip, Γ_stick and σ_θ from these fields and validates them, once; it
        # raises TypeError for a value of the wrong type, naming the field
        design = {name: getattr(self, name) for name in _DESIGN}
        if design["u_max_n"] is None:
            design["u_max_n"] = float("inf")  # None: unlimited, as inf
        h = _core.AdaptiveGms(**design)
        if self.estimates is not None:
            e = self.estimates
            missing = sorted({"mass_kg", "delta_n", "stiffness_n_per_m", "theta_slip"} - set(e))
            if missing:
                raise InputError(f"invalid estimates: missing {', '.join(missing)}")
            h = h.with_estimates(float(e["mass_kg"]), float(e["delta_n"]), [float(v) for v in e["stiffness_n_per_m"]],
                                 [[float(v) for v in row] for row in e["theta_slip"]])
        object.__setattr__(self, "_handle", h)

    @classmethod
    def paper(cls) -> "AdaptiveGMS":
        """κ = 200, η_Δ = 2000 (48), Table I's initial estimates, our documented gains."""
        return cls()

    def gamma_matrices(self) -> Tuple[np.ndarray, float, float]:
        """(Γ_θ's slip block as an n x n matrix, its stick entry, σ_θ) as the core derives and uses them: the
        gains of eq. (30) behind the normalised ``gamma_slip`` and ``gamma_stick``."""
        h = self._handle
        return np.array(h.gamma_theta_slip), h.gamma_theta_stick, h.sigma_theta

    def _core(self, plant: Plant) -> "_core.AdaptiveGms":
        return self._handle


# ---------------------------------------------------------------- references

class _Reference:
    """What every reference shares: it is validated when made, by building its core trajectory for a
    nominal one-second run (``_core(t_end)`` builds it for a real one)."""

    def __post_init__(self):
        self._core(1.0)


@dataclass(frozen=True)
class Step(_Reference):
    """A step to ``amplitude_m`` at ``at_s``.

    By default a point-to-point move with bounded acceleration and speed (``accel_m_per_s2``,
    ``max_speed_m_per_s``), so that ẋ_d and ẍ_d exist as the paper's design assumes (an ideal jump
    makes e_2 = κ e_1 a hundred times larger than in tracking and the gradient laws diverge).
    ``ideal=True`` gives the mathematical step (ẋ_d = ẍ_d = 0).
    """
    amplitude_m: float = 1e-4
    at_s: float = 0.0
    ideal: bool = False
    max_speed_m_per_s: float = 4e-3
    accel_m_per_s2: float = 0.1

    def _core(self, t_end):
        R = _core.Reference
        if self.ideal:
            return R.step(float(self.amplitude_m), float(self.at_s))
        speed, accel = float(self.max_speed_m_per_s), float(self.accel_m_per_s2)
        if self.at_s != 0.0:
            return R.moves([0.0, float(self.amplitude_m)], float(self.at_s), speed, accel)
        return R.moves([float(self.amplitude_m)], 1e9, speed, accel)


@dataclass(frozen=True)
class RandomSteps(_Reference):
    """Seeded random levels, uniform in ±``amplitude_m``, each held ``hold_s``; reached by bounded moves
    as in :class:`Step` (``ideal=True``: jumps)."""
    amplitude_m: float = 5e-4
    hold_s: float = 0.5
    seed: int = 0
    ideal: bool = False
    max_speed_m_per_s: float = 4e-3
    accel_m_per_s2: float = 0.1

    def _core(self, t_end):
        args = (float(self.amplitude_m), float(self.hold_s), float(t_end), int(self.seed))
        if self.ideal:
            return _core.Reference.random_steps(*args)
        return _core.Reference.random_moves(*args, float(self.max_speed_m_per_s), float(self.accel_m_per_s2))


@dataclass(frozen=True)
class Ramp(_Reference):
    """From rest, accelerate at ``accel_m_per_s2`` to ``speed_m_per_s`` and hold it."""
    speed_m_per_s: float = 1e-4
    accel_m_per_s2: float = 0.01

    def _core(self, t_end):
        return _core.Reference.ramp(float(self.speed_m_per_s), float(self.accel_m_per_s2))


@dataclass(frozen=True)
class Triangle(_Reference):
    """±``speed_m_per_s`` legs reversing every ``half_period_s``, blended at ``accel_m_per_s2``."""
    speed_m_per_s: float = 2e-3
    half_period_s: float = 0.5
    accel_m_per_s2: float = 0.1

    def _core(self, t_end):
        return _core.Reference.triangle(float(self.speed_m_per_s), float(self.half_period_s),
                                        float(self.accel_m_per_s2), float(t_end))


@dataclass(frozen=True)
class Multisine(_Reference):
    """Persistently exciting: sines at ``frequencies_hz``, each of velocity amplitude ``speed_each_m_per_s``,
    seeded phases, faded in over ``fade_s``.

    The default is slow (0.11-0.37 Hz, peak speed < 4.8 mm/s, inside Ω): the speed sweeps Ω while the
    blocks slip and reverses about every 2 s, slowly enough to traverse the whole presliding branch.
    A faster multisine (0.7-4.3 Hz) reverses ~8 times a second; the lag after each reversal then
    dominates the gradient laws and the estimates drift (docs/paper-notes.md)."""
    frequencies_hz: Tuple[float, ...] = (0.11, 0.23, 0.37)
    speed_each_m_per_s: float = 1.6e-3
    fade_s: float = 0.2
    seed: int = 1

    def _core(self, t_end):
        return _core.Reference.multisine([float(f) for f in self.frequencies_hz], float(self.speed_each_m_per_s),
                                         float(self.fade_s), int(self.seed))


@dataclass(frozen=True)
class SpeedSweep(_Reference):
    """A triangle wave in *velocity* between ±``max_speed_m_per_s`` with period ``period_s``: the speed
    sweeps the whole of Ω uniformly while slipping, with one reversal every half period. Starts at rest."""
    max_speed_m_per_s: float = 5e-3
    period_s: float = 4.0

    def _core(self, t_end):
        V, P = float(self.max_speed_m_per_s), float(self.period_s)
        if not (np.isfinite(V) and V > 0 and np.isfinite(P) and P > 0):
            raise InputError(f"invalid speed sweep: max_speed_m_per_s = {V} and period_s = {P} must be finite and > 0")
        t, v = [0.0, P / 4], [0.0, V]
        k = 0
        while t[-1] < t_end + P:
            t.append(t[-1] + P / 2)
            v.append(-V if k % 2 == 0 else V)
            k += 1
        return _core.Reference.velocity_knots(t, v)


@dataclass(frozen=True)
class Recorded(_Reference):
    """A recorded position profile; ẋ and ẍ from a cubic spline through it (scipy)."""
    t: Sequence[float]
    x: Sequence[float]

    def __post_init__(self):
        # held as tuples of floats: a frozen dataclass compares and hashes its fields
        for name in ("t", "x"):
            try:
                object.__setattr__(self, name, tuple(float(v) for v in np.asarray(getattr(self, name), float).ravel()))
            except (TypeError, ValueError) as e:
                raise InputError(f"invalid recorded reference {name}: {e}") from None
        self._core(1.0)

    def _core(self, t_end):
        from scipy.interpolate import CubicSpline

        t = np.asarray(self.t, float)
        x = np.asarray(self.x, float)
        if t.ndim != 1 or t.shape != x.shape or len(t) < 4:
            raise InputError("invalid recorded reference: t and x must be 1-D, equally long, >= 4 samples")
        if not np.all(np.isfinite(t)) or not np.all(np.isfinite(x)) or np.any(np.diff(t) <= 0):
            raise InputError("invalid recorded reference: t must strictly increase and all samples be finite")
        cs = CubicSpline(t, x)
        return _core.Reference.samples(t.tolist(), x.tolist(), cs(t, 1).tolist(), cs(t, 2).tolist())


#: The references the command line and sweeps name, with their default durations [s].
REFERENCE_T_END = {"step": 1.0, "random-step": 5.0, "ramp": 4.0, "triangle": 4.0, "multisine": 20.0}


def named_reference(name: str, seed: int = 0) -> "Reference":
    """The reference a name of :data:`REFERENCE_T_END` stands for (``seed``: the random steps' levels, the
    multisine's phases)."""
    if name not in REFERENCE_T_END:
        raise InputError(f"invalid reference = {name!r}: expected one of {', '.join(REFERENCE_T_END)}")
    return {"step": Step, "random-step": lambda: RandomSteps(seed=seed), "ramp": Ramp, "triangle": Triangle,
            "multisine": lambda: Multisine(seed=seed + 1)}[name]()


Controller = Union[PID, Oracle, ModelBased, LuGreObserver, AdaptiveGMS]
Reference = Union[Step, RandomSteps, Ramp, Triangle, Multisine, SpeedSweep, Recorded]


def _linear_gains(plant: Plant, controller) -> Tuple[float, float, float]:
    """(kp, kd, ki) of a controller's linear part on the error (eq. 20 for the oracle and the adaptive
    compensator: kp = 1 + κ², kd = κ (1 + m̂), its robust term off)."""
    if isinstance(controller, PID):
        return float(controller.kp), float(controller.kd), float(controller.ki)
    if isinstance(controller, Oracle):
        mass = plant.mass_kg
    elif isinstance(controller, ModelBased):
        mass = float(controller.mass_kg)
        k = float(controller.kappa)
        return 1.0 + k * k, k * (1.0 + mass), float(controller.ki_n_per_m_s)
    elif isinstance(controller, LuGreObserver):
        mass = float(controller.mass_kg)
    else:
        mass = float(controller.initial_mass_kg)
    k = float(controller.kappa)
    return 1.0 + k * k, k * (1.0 + mass), 0.0


def _stability_note(plant: Plant, controller, sample_s: float, actuation: Optional[Actuation]) -> Optional[str]:
    """Why the run will likely blow up, if the sampled linear loop is unstable; else None (and None for a
    sample period the core will reject with its own error)."""
    if not (np.isfinite(sample_s) and sample_s > 0):
        return None
    kp, kd, ki = _linear_gains(plant, controller)
    delay = 0 if actuation is None else int(actuation.delay_samples)
    rho = float(np.max(np.abs(sampled_loop_poles(plant.mass_kg, kp, kd, ki, sample_s, delay))))
    if rho < 1.0:
        return None
    return (f"the sampled linear loop is unstable: kp = {kp:g}, kd = {kd:g}, ki = {ki:g} on m = {plant.mass_kg:g} kg "
            f"sampled every {sample_s:g} s" + (f" with {delay} samples of delay" if delay else "")
            + f" has a pole at |z| = {rho:.3g} (friction left out); lower the gains or the sample period")


def _truth(plant: Plant, c: AdaptiveGMS) -> Optional["_core.AdaptiveTruth"]:
    f = plant.friction
    # the linear parameterisation's true values exist only for a GMS plant of the estimator's shape
    if not isinstance(f, GMS) or not isinstance(f.stribeck, ExponentialStribeck) or f.blocks != c.blocks:
        return None
    try:
        beta, _, _ = fit_polynomial(f.stribeck, c.order, c.speed_interval_m_per_s)
    except InputError:
        return None  # an invalid Ω: the core rejects it with the controller's own field name
    return _core.AdaptiveTruth(plant.mass_kg, [float(k) for k in f.stiffness_n_per_m],
                               [[float(a * b) for b in beta] for a in f.alpha])


def track(plant: Plant, controller: Controller, reference: Reference, *, t_end: float,
          sample_s: float = DEFAULT_SAMPLE_S, dt: Optional[float] = None, record_every: int = 1,
          sensing: Optional[Sensing] = None, actuation: Optional[Actuation] = None,
          progress: bool = False, description: str = "") -> TrackingResult:
    """Run ``controller`` on ``plant`` following ``reference`` for ``t_end`` seconds.

    The controller runs every ``sample_s`` with a zero-order hold on u; the plant is integrated
    with steps of at most ``dt`` (default: ``sample_s``) and located switches. ``sensing`` and
    ``actuation`` put a drive's encoder, velocity estimate, delay and output limits between the two
    (default: ideal).
    ``progress=True`` shows a progress bar on a terminal.

    Examples
    --------
    >>> import frictionlab as fl
    >>> r = fl.track(fl.Plant.paper(), fl.PID.paper_pd(), fl.Step(1e-4), t_end=0.5)
    >>> bool(1e-7 < abs(r.error[-1]) < 1e-4)    # PD keeps a steady-state error
    True
    """
    if not isinstance(plant, Plant):
        raise InputError(f"invalid plant = {plant!r:.60}: expected a frictionlab.Plant")
    if not hasattr(controller, "_core"):
        raise InputError(f"invalid controller = {controller!r:.60}")
    if not hasattr(reference, "_core"):
        raise InputError(f"invalid reference = {reference!r:.60}")
    if sensing is not None and not isinstance(sensing, Sensing):
        raise InputError(f"invalid sensing = {sensing!r:.60}: expected a frictionlab.Sensing")
    if actuation is not None and not isinstance(actuation, Actuation):
        raise InputError(f"invalid actuation = {actuation!r:.60}: expected a frictionlab.Actuation")
    t_end = float(t_end)
    dt = float(sample_s if dt is None else dt)
    truth = _truth(plant, controller) if isinstance(controller, AdaptiveGMS) else None
    bar = None
    cb = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=100, desc=description or type(controller).__name__, unit="%", leave=False)
        state = {"last": 0}

        def cb(frac):
            n = int(frac * 100)
            bar.update(n - state["last"])
            state["last"] = n
    import warnings
    unstable = _stability_note(plant, controller, float(sample_s), actuation)
    if unstable:
        warnings.warn(unstable, StabilityWarning, stacklevel=2)
    if isinstance(controller, AdaptiveGMS) and actuation is not None and actuation.u_max_n is not None \
            and (controller.u_max_n is None or controller.u_max_n == float("inf")):
        warnings.warn(f"the actuator clips |u| at {actuation.u_max_n:g} N but the adaptive compensator does not know "
                      f"it and will adapt while saturated; give it AdaptiveGMS(u_max_n={actuation.u_max_n:g})",
                      SaturationWarning, stacklevel=2)
    try:
        d = _core.simulate_closed_loop(plant._handle, controller._core(plant), reference._core(t_end), t_end=t_end,
                                       sample=float(sample_s), dt=dt, record_every=int(record_every), truth=truth,
                                       sensing=None if sensing is None else sensing._core(),
                                       actuation=None if actuation is None else actuation._core(), progress=cb)
    except SimulationError as e:
        if unstable:
            raise SimulationError(f"{e}; {unstable}") from None
        raise
    finally:
        if bar is not None:
            bar.close()
    # every signal is a row of one (columns, samples) array from Rust, a view without a copy
    est = {k: d["extra"][j] for j, k in enumerate(d["extra_names"])}
    bound = None
    if "V0" in est:
        err = est["model_error"]
        bound = float(max(err.max(), -err.min()))
        # V = V0 + (Δ̂ - Δ)² / (2 γ_Δ), in one new array
        v = est["delta"] - bound
        v *= v
        v *= 0.5 / controller.gamma_delta
        v += est.pop("V0")
        est["V"] = v
    return TrackingResult(time=d["t"], x_ref=d["x_ref"], v_ref=d["v_ref"], x=d["x"], v=d["v"], u=d["u"],
                          friction=d["friction"], terms={k: d["terms"][j] for j, k in enumerate(d["term_names"])},
                          estimates=est, final_estimates=d.get("estimates"),
                          plant_sticking=d["flags"], plant_block_forces=d["states"],
                          x_measured=d["x_measured"], v_measured=d["v_measured"], u_command=d["u_command"],
                          delta_bound_n=bound, plant_steps=int(d["steps"]), a_ref=d["a_ref"])


def adapt_first(plant: Plant, controller: AdaptiveGMS, seconds: float, *, reference: Optional[Reference] = None,
                sample_s: float = DEFAULT_SAMPLE_S, sensing: Optional[Sensing] = None,
                actuation: Optional[Actuation] = None, progress: bool = False) -> Tuple[AdaptiveGMS, TrackingResult]:
    """Adapt on a persistently exciting multisine for ``seconds`` (the paper's "after convergence"), under
    ``sensing`` and ``actuation`` as :func:`track` takes them.

    Returns the controller carrying the learned estimates, and the adaptation run.
    """
    run = track(plant, controller, reference or Multisine(), t_end=seconds, sample_s=sample_s,
                record_every=max(1, int(round(1e-3 / sample_s))), sensing=sensing, actuation=actuation,
                progress=progress, description="adapting")
    return replace(controller, estimates=run.final_estimates), run


@dataclass(frozen=True)
class AdaptationStage:
    """One stage of a staged adaptation: ``seconds`` on ``reference``, with ``gains`` (AdaptiveGMS
    field overrides, e.g. ``{"gamma_stick": 1e6}``) in place of the controller's own for this stage."""
    seconds: float
    reference: Reference
    gains: Dict[str, float] = field(default_factory=dict)


#: The adaptation behind Figs. 4-5 and Table I (docs/paper-notes.md, "Adaptation schedule"):
#: 1. slip parameters, from a quasi-static speed sweep (period 16 s): the GMS frictional lag is small
#:    when the speed falls slowly through the Stribeck region, so the polynomial learned is the static one;
#: 2. presliding stiffnesses, from a faster sweep (a reversal every 2 s) with the stick gain raised and the
#:    slip gain lowered 100x (the faster sweep's lag would otherwise pull beta_1 down by ~10%).
PAPER_ADAPTATION = (
    AdaptationStage(96.0, SpeedSweep(5.3e-3, 16.0)),
    AdaptationStage(60.0, SpeedSweep(5.3e-3, 4.0), {"gamma_stick": 1.0e6, "gamma_slip": 10.0}),
)


def adapt_in_stages(plant: Plant, controller: AdaptiveGMS, stages: Sequence[AdaptationStage] = PAPER_ADAPTATION, *,
                    sample_s: float = DEFAULT_SAMPLE_S, sensing: Optional[Sensing] = None,
                    actuation: Optional[Actuation] = None, progress: bool = False) -> Tuple[AdaptiveGMS, TrackingResult]:
    """Run :func:`adapt_first` once per stage, each a fresh run from rest that starts from the previous
    stage's estimates. Returns ``controller`` (its own gains) carrying the final estimates, and the
    stages' runs joined end to end (times shifted so they follow each other)."""
    if not stages:
        raise InputError("invalid stages: expected at least one AdaptationStage")
    gains = {f for f in AdaptiveGMS.__dataclass_fields__ if not f.startswith("_")} - {"estimates"}
    unknown = sorted({k for s in stages for k in s.gains} - gains)
    if unknown:
        raise InputError(f"invalid stage gains {unknown}: not AdaptiveGMS fields")
    estimates, runs = controller.estimates, []
    for s in stages:
        _, run = adapt_first(plant, replace(controller, **s.gains, estimates=estimates), s.seconds,
                             reference=s.reference, sample_s=sample_s, sensing=sensing, actuation=actuation,
                             progress=progress)
        estimates = run.final_estimates
        runs.append(run)
    return replace(controller, estimates=estimates), _join(runs)


def _join(runs: Sequence[TrackingResult]) -> TrackingResult:
    """Runs end to end: the times of each shifted to start one sample after the previous ends."""
    if len(runs) == 1:
        return runs[0]
    times, t0 = [], 0.0
    for r in runs:
        times.append(r.time + t0)
        step = r.time[1] - r.time[0] if len(r.time) > 1 else 0.0
        t0 = times[-1][-1] + step
    series = {f: np.concatenate([getattr(r, f) for r in runs])
              for f in ("x_ref", "v_ref", "x", "v", "u", "friction", "x_measured", "v_measured", "u_command")}
    bounds = [r.delta_bound_n for r in runs if r.delta_bound_n is not None]
    return TrackingResult(
        time=np.concatenate(times), **series,
        terms={k: np.concatenate([r.terms[k] for r in runs]) for k in runs[0].terms},
        estimates={k: np.concatenate([r.estimates[k] for r in runs])
                   for k in runs[0].estimates if all(k in r.estimates for r in runs)},
        final_estimates=runs[-1].final_estimates,
        plant_sticking=np.concatenate([r.plant_sticking for r in runs], axis=1),
        plant_block_forces=np.concatenate([r.plant_block_forces for r in runs], axis=1),
        delta_bound_n=max(bounds) if bounds else None,
        plant_steps=sum(r.plant_steps for r in runs) if all(r.plant_steps is not None for r in runs) else None,
        a_ref=np.concatenate([r.a_ref for r in runs]) if all(r.a_ref is not None for r in runs) else None)
