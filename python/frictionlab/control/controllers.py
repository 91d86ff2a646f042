"""The controllers, and **the controller registry** (:data:`CONTROLLERS`): what the command line and
sweep files name, each entry a factory.

The paper's controllers: PD (49), PID (50), the robust adaptive GMS compensator (18)-(31) and the
oracle compensator (true friction; a yardstick, not a realisable controller); and the model-based
compensator and the LuGre observer. Every default the paper leaves open is documented in
docs/paper-notes.md. Each class validates itself when made (through the core) and hands the core its
controller (``_core(plant)``) and its linear part on the error (``linear_gains``), the two things a run
asks of it.

A new controller: its core file (with its line in the core's controller registry, beside its
``mod`` line), its class here on :class:`_Parameterised` with its line in :data:`CONTROLLERS`, and its
docs (docs/architecture.md, "A new controller").
"""
from __future__ import annotations

import inspect
import math
import warnings
from dataclasses import dataclass, field
from typing import Callable, ClassVar, Dict, Literal, Optional, Tuple, Union

import numpy as np

from .._core import (AdaptiveGms, Controller as CoreController, LuGreObserver as CoreLuGreObserver,
                     ModelBased as CoreModelBased, Oracle as CoreOracle, adaptive_design_defaults,
                     controller_parameters)
from .._errors import InputError
from ..identify.steady import fit_polynomial
from ..io.files import load_plant
from ..models.friction import (check_registered_friction, core_values, FrictionModel, GMS, LuGre, Parameter,
                               Plant)

__all__ = ["PID", "DOB", "FrictionFeedforward", "FriedlandPark", "dob_cutoff_rule", "Oracle", "ModelBased", "LuGreObserver", "AdaptiveGMS", "Controller", "ControllerEntry",
           "CONTROLLERS", "make_controller"]


def _feedback_gains(kappa: float, mass_kg: float, ki: float = 0.0) -> Tuple[float, float, float]:
    """(kp, kd, ki) of eq. (20)'s feedback on the error: kp = 1 + κ², kd = κ (1 + m)."""
    k = float(kappa)
    return 1.0 + k * k, k * (1.0 + float(mass_kg)), float(ki)


#: The parameters of every controller of the core's registry (those built from a parameter list,
#: :class:`_Parameterised`): name -> tuple of :class:`~frictionlab.models.Parameter`, with units.
CONTROLLER_PARAMETERS: Dict[str, Tuple[Parameter, ...]] = {
    kind: tuple(Parameter(*row) for row in rows) for kind, rows in controller_parameters()}


class _Parameterised:
    """A controller of the core's registry, built from its parameter list by the binding's one
    class (``CoreController``): its fields are named as its parameters, ``kind`` is its line in
    the core's ``for_each_controller!``. A subclass adds only what is its own (``linear_gains``,
    named constructors)."""

    kind: ClassVar[str]

    @classmethod
    def parameters(cls) -> Tuple[Parameter, ...]:
        """The controller's parameters, with their units (the core's list)."""
        return CONTROLLER_PARAMETERS[cls.kind]

    def __post_init__(self):
        self._core(None)  # validates now, not when a run starts

    def _core(self, plant: Optional[Plant]) -> "CoreController":
        return CoreController(self.kind, core_values(self, self.parameters())[1])


@dataclass(frozen=True)
class PID(_Parameterised):
    """``u = kp e + ki ∫e dt + kd ė``, e = x_d - x. ``ki = 0`` is PD.

    ``integral_limit_n`` clamps ``|ki ∫e|`` (anti-windup); None (default, as in the paper) disables it.
    ``derivative="measurement"``: the derivative term is ``-kd v̂`` (the measured velocity alone, no
    kick from the reference's velocity), as many drives and the EMPS benchmark's stage run it.
    """

    kp: float
    ki: float
    kd: float
    integral_limit_n: Optional[float] = None
    derivative: Literal["error", "measurement"] = "error"

    @classmethod
    def paper_pd(cls) -> "PID":
        """Eq. (49): k_P = 4e4, k_D = 200."""
        return cls(kp=4e4, ki=0.0, kd=200.0)

    @classmethod
    def paper_pid(cls) -> "PID":
        """Eq. (50): k_P = 4e4, k_I = 4e5, k_D = 200."""
        return cls(kp=4e4, ki=4e5, kd=200.0)

    kind = "pid"

    def linear_gains(self, plant: Plant) -> Tuple[float, float, float]:
        """(kp, kd, ki) on the error."""
        return float(self.kp), float(self.kd), float(self.ki)


@dataclass(frozen=True)
class DOB(_Parameterised):
    """The disturbance observer on the paper's PD (the core's ``control::dob``):
    ``u_k = kp e + kd ė + m_n ẍ_d + d̂_k``, the disturbance the nominal mass does not explain through a
    low-pass of bandwidth W, ``d̂ = Q (u - m_n s v̂)``. First order (``dob_order = 1``, ``Q = W/(s+W)``):
    ``ξ_k = e^{-W T} ξ_{k-1} + (1 - e^{-W T}) (u_{k-1} + m_n W v̂_k)``, ``d̂_k = ξ_k - m_n W v̂_k``, ξ_0 = 0,
    u_{-1} = 0; second order: ``Q = W²/(s+W)²``, its state space discretised exactly under a zero-order
    hold. ``u_{k-1}`` is the observer's own last command. W must lie below π/T_s (a run at a sample
    period that breaks it stops with a named error).
    """

    kp: float
    kd: float
    dob_mass_kg: float
    dob_cutoff_rad_per_s: float
    dob_order: int = 1

    kind = "dob"

    @classmethod
    def for_plant(cls, plant: Plant, cutoff_rad_per_s: float = 3000.0, order: int = 1,
                  mass_kg: Optional[float] = None) -> "DOB":
        """The paper's PD gains (k_P = 4e4, k_D = 200) with the observer at ``cutoff_rad_per_s`` and
        the nominal mass ``mass_kg`` (default: the plant's own, what a perfect identification gives)."""
        return cls(kp=4e4, kd=200.0, dob_mass_kg=plant.mass_kg if mass_kg is None else mass_kg,
                   dob_cutoff_rad_per_s=cutoff_rad_per_s, dob_order=order)

    def linear_gains(self, plant: Plant) -> Tuple[float, float, float]:
        """(kp, kd, ki) on the error: the PD's (the observer's own dynamics left out)."""
        return float(self.kp), float(self.kd), 0.0

    def check_sample(self, sample_s: float) -> None:
        """A named error unless W < π/T_s (the observer's discretisation needs it)."""
        _check_cutoff(self.dob_cutoff_rad_per_s, sample_s)


def _check_cutoff(cutoff: float, sample_s: float, name: str = "dob_cutoff_rad_per_s") -> None:
    if not cutoff * sample_s < math.pi:
        raise InputError(f"invalid {name} = {cutoff:g}: at a sample period of "
                         f"{sample_s:g} s it must be below pi/T_s = {math.pi / sample_s:g} rad/s")


def dob_cutoff_rule(sample_s: float, delay_samples: int = 0) -> float:
    """The observer bandwidth the league tunes with (docs/controllers.md, "Tuning the observer"):
    ``W = min(0.25 / T_s, 0.5 / (d T_s))``, T_s the sample period and d the samples of delay between the
    measurement and the force (d = 0: the first term alone). Measured on the paper's plant and
    triangle (``python benchmarks/dob_tuning.py``): the error is least at W T_s = 0.25 at 10 kHz (one
    or two samples of delay do not move the optimum), and with 4 to 12 samples of delay the loop
    stays stable up to W d T_s = 2.1 to 1.2; the second term keeps at least twice that margin. The paper's 10 kHz loop: 2500 rad/s."""
    if not (isinstance(sample_s, (int, float)) and sample_s > 0 and math.isfinite(sample_s)):
        raise InputError(f"invalid sample_s = {sample_s!r}: it must be a finite number > 0")
    if not (int(delay_samples) == delay_samples and delay_samples >= 0):
        raise InputError(f"invalid delay_samples = {delay_samples!r}: it must be a whole number >= 0")
    w = DOB_RULE_FACTOR / float(sample_s)
    if delay_samples:
        w = min(w, DOB_RULE_DELAY_FACTOR / (float(sample_s) * int(delay_samples)))
    return w


#: The factors of :func:`dob_cutoff_rule`.
DOB_RULE_FACTOR = 0.25
DOB_RULE_DELAY_FACTOR = 0.5


@dataclass(frozen=True)
class FriedlandPark(_Parameterised):
    """The Friedland–Park Coulomb-friction observer (1992) on the paper's PD (the core's
    ``control::friedland_park``): ``â = z - k h(v̂)``, ``ż = (k/m) σ(v̂) (u - â σ(v̂))``, sampled by forward
    Euler with the last command; ``u = kp e + kd ė + m ẍ_d + â σ(v̂)``, σ the sign smoothed over
    ``smoothing_band_m_per_s`` and h its integral. The estimate converges at ``k/m`` while the stage
    moves; ``k T_s / m`` must be below 1."""

    kp: float
    kd: float
    fp_mass_kg: float
    fp_gain_n_s_per_m: float
    smoothing_band_m_per_s: float = 0.0
    fp_initial_n: float = 0.0

    kind = "friedland-park"

    @classmethod
    def for_plant(cls, plant: Plant, rate_per_s: float = 1000.0, smoothing_band_m_per_s: float = 1e-5,
                  mass_kg: Optional[float] = None, initial_n: float = 0.0) -> "FriedlandPark":
        """The paper's PD gains with the observer converging at ``rate_per_s`` (k = m · rate) and the
        mass ``mass_kg`` (default: the plant's own)."""
        m = plant.mass_kg if mass_kg is None else mass_kg
        return cls(kp=4e4, kd=200.0, fp_mass_kg=m, fp_gain_n_s_per_m=m * float(rate_per_s),
                   smoothing_band_m_per_s=smoothing_band_m_per_s, fp_initial_n=initial_n)

    def linear_gains(self, plant: Plant) -> Tuple[float, float, float]:
        """(kp, kd, ki) on the error: the PD's."""
        return float(self.kp), float(self.kd), 0.0

    def check_sample(self, sample_s: float) -> None:
        """A named error unless k T_s / m < 1."""
        if not self.fp_gain_n_s_per_m * sample_s / self.fp_mass_kg < 1.0:
            raise InputError(f"invalid fp_gain_n_s_per_m = {self.fp_gain_n_s_per_m:g}: at a sample period of "
                             f"{sample_s:g} s, k T_s / m must be below 1 (k < {self.fp_mass_kg / sample_s:g})")


@dataclass(frozen=True)
class FrictionFeedforward(_Parameterised):
    """Friction feed-forward from a static curve (the core's ``control::feedforward``): the paper's PD,
    the mass feed-forward and the curve at the reference velocity,
    ``u = kp e + kd ė + m_n ẍ_d + s(|ẋ_d|) σ_δ(ẋ_d) + σ₂ ẋ_d``, the sign smoothed over a band,
    ``σ_δ(v) = clamp(v/δ, -1, 1)`` (δ = ``smoothing_band_m_per_s``; 0: the bare sign), the curve
    evaluated exactly.
    """

    kp: float
    kd: float
    ff_mass_kg: float
    stribeck: object
    viscous_n_s_per_m: float = 0.0
    smoothing_band_m_per_s: float = 1e-5

    kind = "feedforward"

    @classmethod
    def from_plant(cls, plant: Plant, smoothing_band_m_per_s: Optional[float] = None) -> "FrictionFeedforward":
        """The paper's PD gains with ``plant``'s mass and its model's steady curve (its Stribeck curve
        and viscous level; Dahl: F_C; Maxwell-slip: the thresholds' sum; terms left out): what a
        perfect identification of the static curve gives. ``smoothing_band_m_per_s`` default 1e-5 m/s."""
        if not isinstance(plant, Plant):
            raise TypeError(f"invalid plant = {plant!r:.60}: expected a frictionlab.Plant")
        curve, viscous = plant.friction.steady_curve()
        band = 1e-5 if smoothing_band_m_per_s is None else smoothing_band_m_per_s
        return cls(kp=4e4, kd=200.0, ff_mass_kg=plant.mass_kg, stribeck=curve, viscous_n_s_per_m=viscous,
                   smoothing_band_m_per_s=band)

    def linear_gains(self, plant: Plant) -> Tuple[float, float, float]:
        """(kp, kd, ki) on the error: the PD's."""
        return float(self.kp), float(self.kd), 0.0


@dataclass(frozen=True)
class Oracle:
    """Eq. (20) with the plant's true friction and mass (no robust term): a yardstick."""

    kappa: float = 200.0

    def __post_init__(self):
        CoreOracle(1.0, float(self.kappa))  # validates κ now; the mass is the plant's

    def linear_gains(self, plant: Plant) -> Tuple[float, float, float]:
        """(kp, kd, ki) of eq. (20) with the plant's mass, its friction term left out."""
        return _feedback_gains(self.kappa, plant.mass_kg)

    def _core(self, plant: Plant) -> "CoreOracle":
        return CoreOracle(plant.mass_kg, float(self.kappa))


@dataclass(frozen=True)
class ModelBased:
    """Eq. (20)'s feedback with a known mass, an optional integral, and the friction of an identified
    dynamic model integrated inside the controller:
    ``u = m (ẍ_d + κ ė₁) + κ e₂ + e₁ + k_I ∫e₁ + F̂`` (the oracle's and the adaptive compensator's
    feedback, so the three differ only in F̂).

    ``follow`` says which motion the model's states follow: ``"desired"`` (feedforward: no sensor noise
    or delay; F̂ read at the middle of the coming sample), ``"measured"`` (the measured displacement
    over the last sample), or ``"both"`` (states from the measured motion, F̂ predicted half a sample
    ahead along the desired velocity). :meth:`from_params` builds one from a parameter file, such as
    ``frictionlab identify`` writes (its ``mass_kg`` included).
    """

    friction: FrictionModel
    mass_kg: float = 1.0
    kappa: float = 200.0
    ki_n_per_m_s: float = 0.0
    follow: Literal["desired", "measured", "both"] = "desired"
    #: A disturbance observer beside the model (0: none): its bandwidth W [rad/s] and order; it
    #: estimates what the model misses, ``d̂ = Q (u - F̂ - m s v̂)``, and adds it.
    dob_cutoff_rad_per_s: float = 0.0
    dob_order: int = 1
    #: Deprecated: the old name of ``follow`` ("drive" means the servo drive elsewhere).
    drive: Optional[str] = field(default=None, repr=False, compare=False)
    _handle: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        if self.drive is not None:
            warnings.warn("ModelBased(drive=...) is deprecated: use follow=...", DeprecationWarning, stacklevel=3)
            object.__setattr__(self, "follow", self.drive)
            object.__setattr__(self, "drive", None)
        check_registered_friction(self.friction)
        object.__setattr__(self, "_handle", CoreModelBased(
            self.friction._handle, mass_kg=float(self.mass_kg), kappa=float(self.kappa),
            ki_n_per_m_s=float(self.ki_n_per_m_s), follow=str(self.follow),
            dob_cutoff_rad_per_s=float(self.dob_cutoff_rad_per_s), dob_order=int(self.dob_order)))

    @classmethod
    def from_plant(cls, plant: Plant, **kw) -> "ModelBased":
        """The compensator with a plant's friction and mass (a plant's true ones: the best case); ``kw``
        sets the other fields."""
        return cls(**{"friction": plant.friction, "mass_kg": plant.mass_kg, **kw})

    @classmethod
    def from_params(cls, path, **kw) -> "ModelBased":
        """The compensator with the friction and mass of a parameter file (``.toml`` or ``.json``)."""

        return cls.from_plant(load_plant(path), **kw)

    def linear_gains(self, plant: Plant) -> Tuple[float, float, float]:
        """(kp, kd, ki) of eq. (20) with its mass and integral, the friction term left out."""
        return _feedback_gains(self.kappa, self.mass_kg, self.ki_n_per_m_s)

    def check_sample(self, sample_s: float) -> None:
        """With an observer: a named error unless W < π/T_s."""
        if self.dob_cutoff_rad_per_s:
            _check_cutoff(self.dob_cutoff_rad_per_s, sample_s)

    def _core(self, plant: Plant) -> "CoreModelBased":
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
    >>> r = fl.track(plant, fl.LuGreObserver(plant.friction), fl.Triangle(), t_end_s=1.0)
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
            raise TypeError(f"invalid friction = {self.friction!r:.60}: the LuGre observer runs a frictionlab.LuGre")
        object.__setattr__(self, "_handle", CoreLuGreObserver(
            self.friction._handle, mass_kg=float(self.mass_kg), kappa=float(self.kappa),
            observer_gain_per_s=float(self.observer_gain_per_s)))

    @classmethod
    def from_plant(cls, plant: Plant, **kw) -> "LuGreObserver":
        """The compensator with a LuGre plant's own model and mass; ``kw`` sets the other fields."""
        return cls(**{"friction": plant.friction, "mass_kg": plant.mass_kg, **kw})

    def linear_gains(self, plant: Plant) -> Tuple[float, float, float]:
        """(kp, kd, ki) of eq. (20) with its mass, the friction term left out."""
        return _feedback_gains(self.kappa, self.mass_kg)

    def _core(self, plant: Plant) -> "CoreLuGreObserver":
        return self._handle


#: The adaptive compensator's design fields and their defaults, in order, as the core holds them
#: (``AdaptiveGmsDesign::paper()``): the class below takes its fields and defaults from here.
_DESIGN: Dict[str, object] = dict(adaptive_design_defaults())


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

    ``velocity_filter_rad_per_s``: the noise mend, a low-pass on the measured velocity (0: none; docs/controllers.md).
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
    velocity_filter_rad_per_s: float = _DESIGN["velocity_filter_rad_per_s"]
    estimates: Optional[dict] = field(default=None, compare=False)
    _handle: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        # the core derives Γ_slip, Γ_stick and σ_θ from these fields and validates them, once; it
        # raises TypeError for a value of the wrong type, naming the field
        design = {name: getattr(self, name) for name in _DESIGN}
        if design["u_max_n"] is None:
            design["u_max_n"] = float("inf")  # None: unlimited, as inf
        h = AdaptiveGms(**design)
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

    @classmethod
    def from_plant(cls, plant: Plant, **kw) -> "AdaptiveGMS":
        """The compensator started from an identified GMS plant, the way a user would start it after
        ``frictionlab identify``: its blocks and stiffnesses, β̂(0) the least-squares polynomial of
        the plant's Stribeck curve on Ω (as Table I's LS column is fitted), m̂(0) its mass (the mass
        range widened to hold it, if it must be). ``kw`` sets the other design fields."""

        f = plant.friction
        if not isinstance(f, GMS):
            raise InputError(f"invalid plant: the adaptive compensator starts from a GMS model, not {f.kind}")
        order = int(kw.get("order", _DESIGN["order"]))
        omega = kw.get("speed_interval_m_per_s", _DESIGN["speed_interval_m_per_s"])
        beta, _, _ = fit_polynomial(f.stribeck, order, tuple(omega))
        lo, hi = kw.get("mass_range_kg", _DESIGN["mass_range_kg"])
        m = float(plant.mass_kg)
        start = dict(blocks=len(f.stiffness_n_per_m), initial_stiffness_n_per_m=tuple(f.stiffness_n_per_m),
                     initial_beta=tuple(float(b) for b in beta), initial_mass_kg=m,
                     mass_range_kg=(min(lo, 0.5 * m), max(hi, 2.0 * m)))
        return cls(**{**start, **kw})

    def gamma_matrices(self) -> Tuple[np.ndarray, float, float]:
        """(Γ_θ's slip block as an n x n matrix, its stick entry, σ_θ) as the core derives and uses them: the
        gains of eq. (30) behind the normalised ``gamma_slip`` and ``gamma_stick``."""
        h = self._handle
        return np.array(h.gamma_theta_slip), h.gamma_theta_stick, h.sigma_theta

    def linear_gains(self, plant: Plant) -> Tuple[float, float, float]:
        """(kp, kd, ki) of eq. (20) with the initial mass estimate, the robust term off."""
        return _feedback_gains(self.kappa, self.initial_mass_kg)

    def _core(self, plant: Plant) -> "AdaptiveGms":
        return self._handle



Controller = Union[PID, DOB, FrictionFeedforward, FriedlandPark, Oracle, ModelBased, LuGreObserver, AdaptiveGMS]


@dataclass(frozen=True)
class ControllerEntry:
    """A controller as the command line and sweep files name it.

    ``build(plant, model, **options)`` makes it for a plant; ``model`` is the plant whose friction
    and mass a model-based controller compensates (``uses_model``: ``--friction-params``, else the
    plant itself). ``options`` are the keywords ``build`` takes (None values are left out: the
    controller's default).
    """

    name: str
    help: str
    build: Callable[..., Controller]
    options: Tuple[str, ...] = ()
    uses_model: bool = False


#: What the adaptive model-based compensator's entry takes: the loop its rule tunes from, and overrides.
_ADAPTIVE_MODEL_OPTIONS = ("sample_s", "delay_samples", "encoder_resolution_m", "position_noise_m", "u_max_n",
                           "forgetting", "gain", "observer_rad_per_s")


def _adaptive_model(model: Plant, **o):
    from .adaptive_model import AdaptiveModel  # it builds on this module's helpers
    return AdaptiveModel.for_plant(model, **o)


#: **The controller registry**: name -> entry, in the order the command line lists them.
CONTROLLERS: Dict[str, ControllerEntry] = {e.name: e for e in (
    ControllerEntry("pd", "PD, eq. (49)", lambda plant, model: PID.paper_pd()),
    ControllerEntry("pid", "PID, eq. (50)", lambda plant, model: PID.paper_pid()),
    # told the drive's limit, so that its laws pause while the command saturates
    ControllerEntry("adaptive", "the robust adaptive GMS compensator, eqs. (18)-(31)",
                    lambda plant, model, **o: AdaptiveGMS(**o), options=("u_max_n",)),
    ControllerEntry("adaptive-identified", "the adaptive compensator started from an identified model",
                    lambda plant, model, **o: AdaptiveGMS.from_plant(model, **o), options=("u_max_n",),
                    uses_model=True),
    ControllerEntry("dob", "the paper's PD, the mass feed-forward and a disturbance observer",
                    lambda plant, model, **o: DOB.for_plant(plant, **o), options=("cutoff_rad_per_s", "order", "mass_kg")),
    ControllerEntry("feedforward", "the paper's PD, the mass feed-forward and a static friction curve at the "
                                   "reference velocity", lambda plant, model, **o: FrictionFeedforward.from_plant(model, **o),
                    options=("smoothing_band_m_per_s",), uses_model=True),
    ControllerEntry("friedland-park", "the paper's PD, the mass feed-forward and the Friedland-Park Coulomb "
                    "observer (1992)", lambda plant, model, **o: FriedlandPark.for_plant(model, **o),
                    options=("rate_per_s", "smoothing_band_m_per_s"), uses_model=True),
    ControllerEntry("oracle", "eq. (20) with the plant's true friction (a yardstick)", lambda plant, model: Oracle()),
    ControllerEntry("model-based", "eq. (20) plus an identified model's friction",
                    lambda plant, model, **o: ModelBased.from_plant(model, **o), options=("follow",), uses_model=True),
    ControllerEntry("model-based-dob", "the model-based compensator and a disturbance observer for what the "
                    "model misses", lambda plant, model, cutoff_rad_per_s=2500.0, order=1, **o: ModelBased.from_plant(
                        model, dob_cutoff_rad_per_s=cutoff_rad_per_s, dob_order=order, **o),
                    options=("follow", "cutoff_rad_per_s", "order"), uses_model=True),
    ControllerEntry("adaptive-model", "the identified model with its mass, levels and offset estimated online and an "
                    "observer for the rest, tuned by its rule from the loop", lambda plant, model, **o: _adaptive_model(
                        model, **o), options=_ADAPTIVE_MODEL_OPTIONS, uses_model=True),
    ControllerEntry("lugre-observer", "the LuGre observer-based compensator (1995)",
                    lambda plant, model, **o: LuGreObserver.from_plant(model, **o),
                    options=("observer_gain_per_s",), uses_model=True),
)}


def make_controller(name: str, plant: Plant, *, model: Optional[Plant] = None,
                    names: Optional[Dict[str, str]] = None, **options) -> Controller:
    """The controller :data:`CONTROLLERS` names, for ``plant``; ``model``: what a model-based one
    compensates (default: the plant). An option the controller does not take is an error naming it
    (None: not given). ``names``: how the caller's user names the options, ``model`` and
    ``controller`` in messages (the command line's flags); by default, as here."""
    label = {"controller": "controller", **(names or {})}.get
    entry = CONTROLLERS.get(name)
    if entry is None:
        raise InputError(f"invalid {label('controller')} = {name!r}: expected one of {', '.join(CONTROLLERS)}")

    def refuse(key: str, users):
        users = list(users)
        many = len(users) > 1
        names = ", ".join(users[:-1]) + " and " + users[-1] if many else (users[0] if users else "no")
        raise InputError(f"invalid {label(key, key)}: only the {names} "
                         f"controller{'s use' if many else ' uses'} it (got {label('controller')} {name})")

    given = {k: v for k, v in options.items() if v is not None}
    for k in given:
        if k not in entry.options:
            refuse(k, (e.name for e in CONTROLLERS.values() if k in e.options))
    if model is not None and not entry.uses_model:
        refuse("model", (e.name for e in CONTROLLERS.values() if e.uses_model))
    return entry.build(plant, plant if model is None else model, **given)
