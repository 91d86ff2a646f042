"""The adaptive model-based compensator (the core's ``control::adaptive_model``; docs/controllers.md,
"The adaptive model-based compensator") and its tuning rule, :func:`adaptive_model_rule`.

``u = m̂ (ẍ_d + κ ė₁) + κ e₂ + e₁ + λ̂⁺ F⁺ + λ̂⁻ F⁻ + F̂₀ + P̂(x) + d̂``: the identified model ``F`` (any
registry model, with its terms) driven along the desired motion over the slot the command is applied
in; the mass, a friction level per direction, an offset and (optionally) a position map's harmonics
estimated by recursive least squares with forgetting on the zero-order-hold plant's exact identity,
filtered; an observer for what remains.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Tuple

from .._core import AdaptiveModel as CoreAdaptiveModel
from .._errors import InputError
from ..io.files import load_plant
from ..models.friction import FrictionModel, Plant, check_registered_friction
from .controllers import _check_cutoff, _feedback_gains

__all__ = ["AdaptiveModel", "adaptive_model_rule", "ESTIMATES"]

#: The estimates the core reports after its force terms; :func:`track` moves them from
#: ``TrackingResult.terms`` (forces, which sum to the command) to ``TrackingResult.estimates``.
ESTIMATES = ("mass_estimate_kg", "level_plus", "level_minus", "offset_n")


@dataclass(frozen=True)
class AdaptiveModel:
    """The adaptive model-based compensator (module docs). Build it with :meth:`for_plant` (the tuning
    rule) or give every field. ``delay_samples``: the samples between the command and the plant the
    drive adds (the league's actuation delay); ``forgetting``: λ a sample, in (0, 1]; ``gain``: the
    initial covariance's scale (> 0); ``observer_rad_per_s``: W (0: none), below π/T_s;
    ``u_max_n``: the drive's limit (no learning while saturated)."""

    friction: FrictionModel
    mass_kg: float = 1.0
    kappa: float = 200.0
    delay_samples: int = 0
    filter_rad_per_s: float = 1000.0
    forgetting: float = 1.0 - 1e-4 / 2.0
    gain: float = 0.5
    residual_n: float = 0.05
    mass_bounds_kg: Optional[Tuple[float, float]] = None
    level_bounds: Tuple[float, float] = (0.25, 4.0)
    offset_max_n: float = 0.5
    excitation_m_per_s: float = 1e-5
    error_gate_m: float = 1e-6
    mass_gate_m_per_s2: float = 0.0
    observer_rad_per_s: float = 0.0
    u_max_n: float = math.inf
    map_period_m: float = 0.0
    map_harmonics: int = 0
    map_max_n: float = 0.0
    _handle: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        check_registered_friction(self.friction)
        for name in ("delay_samples", "map_harmonics"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise InputError(f"invalid {name} = {v!r}: a whole number >= 0")
        m = float(self.mass_kg)
        mb = self.mass_bounds_kg if self.mass_bounds_kg is not None else (0.5 * m, 3.0 * m)
        object.__setattr__(self, "mass_bounds_kg", (float(mb[0]), float(mb[1])))
        object.__setattr__(self, "_handle", CoreAdaptiveModel(
            self.friction._handle, mass_kg=m, kappa=float(self.kappa), delay_samples=int(self.delay_samples),
            filter_rad_per_s=float(self.filter_rad_per_s), forgetting=float(self.forgetting), gain=float(self.gain),
            residual_n=float(self.residual_n), mass_bounds_kg=self.mass_bounds_kg, level_bounds=(float(self.level_bounds[0]), float(self.level_bounds[1])),
            offset_max_n=float(self.offset_max_n), excitation_m_per_s=float(self.excitation_m_per_s),
            error_gate_m=float(self.error_gate_m), mass_gate_m_per_s2=float(self.mass_gate_m_per_s2),
            observer_rad_per_s=float(self.observer_rad_per_s), u_max_n=float(self.u_max_n),
            map_period_m=float(self.map_period_m), map_harmonics=int(self.map_harmonics),
            map_max_n=float(self.map_max_n)))

    @classmethod
    def for_plant(cls, plant: Plant, *, sample_s: float = 1e-4, delay_samples: int = 0,
                  encoder_resolution_m: float = 0.0, position_noise_m: float = 0.0, **kw) -> "AdaptiveModel":
        """The compensator for an identified plant (its friction and mass), tuned by
        :func:`adaptive_model_rule` from the loop's sample period, delay and encoder; ``kw`` overrides
        any field."""
        rule = adaptive_model_rule(plant, sample_s=sample_s, delay_samples=delay_samples,
                                   encoder_resolution_m=encoder_resolution_m, position_noise_m=position_noise_m)
        return cls(**{"friction": plant.friction, "mass_kg": plant.mass_kg, **rule, **kw})

    @classmethod
    def from_params(cls, path, **kw) -> "AdaptiveModel":
        """The compensator for the friction and mass of a parameter file (``frictionlab identify``'s):
        the file must give the mass the estimator starts from (a named error otherwise)."""
        return cls.for_plant(load_plant(path, require_mass=True), **kw)

    def linear_gains(self, plant: Plant) -> Tuple[float, float, float]:
        """(kp, kd, ki) of eq. (20) with the starting mass, the friction term left out."""
        return _feedback_gains(self.kappa, self.mass_kg)

    def check_sample(self, sample_s: float) -> None:
        """A named error unless the filter's and the observer's bandwidths lie below π/T_s."""
        for name in ("filter_rad_per_s", "observer_rad_per_s"):
            _check_cutoff(float(getattr(self, name)), sample_s, name)

    def _core(self, plant: Plant) -> "CoreAdaptiveModel":
        return self._handle


#: The rule's constants (docs/controllers.md, "Tuning the adaptive model-based compensator").
RULE_FILTER_FACTOR = 0.1        # ω_f (d + 1) T_s
RULE_FILTER_NOISE = 0.01        # m ω_f² δ <= this × the model's Coulomb level
RULE_FORGETTING_S = 1.0         # λ = 1 - T_s / this
RULE_OBSERVER_FACTOR = 0.75     # W (d + 1) T_s
RULE_RESIDUAL = 0.25            # σ >= this × F_C
RULE_ERROR_GATE = 100.0         # e_gate = this × δ (at least 1 µm)
RULE_MASS_GATE = 10.0           # a_gate = this × ω_f² δ
RULE_GATE_COUNTS = 2.0          # v_gate = this × δ / T_s


def adaptive_model_rule(plant: Plant, *, sample_s: float, delay_samples: int = 0, encoder_resolution_m: float = 0.0,
                        position_noise_m: float = 0.0) -> dict:
    """The tuning rule of docs/controllers.md: every field of :class:`AdaptiveModel` but the model and
    the mass from the loop's sample period ``T_s``, the delay ``d`` and the encoder's resolution ``q``
    and noise ``σ`` (``δ = q/√12 + σ``, the position's error), and the model's Coulomb level ``F_C``:

    * ``filter_rad_per_s`` ``ω_f = min(0.1 / ((d+1) T_s), √(0.01 F_C / (m δ)))``: the regression's
      second difference carries ``m ω_f² δ`` of noise, at most 1 % of the friction level;
    * ``residual_n`` ``σ = max(m ω_f² δ, F_C / 4)``: how far one sample is trusted. The sensor's part
      (``m ω_f² δ``, about 1 mN behind the league's encoder) is far below a quarter of the Coulomb level;
      the floor keeps the first second's data, collinear while the motion keeps one direction and one
      acceleration, from throwing the estimates to their bounds (measured: the multisine behind the
      league's encoder, m̂ within 8 % instead of banging between its bounds), and costs no accuracy;
    * ``forgetting`` ``λ = 1 − T_s / 1 s`` (a one-second memory: drifts of minutes are tracked, a
      payload change within seconds);
    * ``observer_rad_per_s`` ``W = 0.25 / ((d + 1) T_s)``;
    * ``excitation_m_per_s`` ``v_gate = max(2 δ / T_s, 1e-6)``: nothing learned below two position
      errors a sample;
    * ``error_gate_m`` ``e_gate = max(100 δ, 1 µm)``: nothing learned while the stage does not follow
      (the friction regressor is the model along the desired motion);
    * ``mass_gate_m_per_s2`` ``a_gate = 10 ω_f² δ``: the mass is held while the filtered acceleration
      is within ten times the position's error after the filter (ideal sensing: never held);
    * the bounds: the mass ``[m/2, 3m]``, each level ``[1/4, 4]``, the offset ``|F₀| ≤ F_C``.
    """
    for name, v in (("sample_s", sample_s),):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise InputError(f"invalid {name} = {v!r}: it must be a finite number > 0")
    if isinstance(delay_samples, bool) or not isinstance(delay_samples, int) or delay_samples < 0:
        raise InputError(f"invalid delay_samples = {delay_samples!r}: a whole number >= 0")
    for name, v in (("encoder_resolution_m", encoder_resolution_m), ("position_noise_m", position_noise_m)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise InputError(f"invalid {name} = {v!r}: it must be a finite number >= 0")
    t, d = float(sample_s), int(delay_samples)
    delta = float(encoder_resolution_m) / math.sqrt(12.0) + float(position_noise_m)
    m = float(plant.mass_kg)
    curve, _ = plant.friction.steady_curve()
    fc = abs(float(curve.coulomb_n)) or 0.1
    wf = RULE_FILTER_FACTOR / ((d + 1) * t)
    if delta > 0:
        wf = min(wf, math.sqrt(RULE_FILTER_NOISE * fc / (m * delta)))
    return {
        "delay_samples": d,
        "filter_rad_per_s": wf,
        "residual_n": max(m * wf * wf * delta, RULE_RESIDUAL * fc),
        "forgetting": 1.0 - t / RULE_FORGETTING_S,
        "observer_rad_per_s": RULE_OBSERVER_FACTOR / ((d + 1) * t),
        "excitation_m_per_s": max(RULE_GATE_COUNTS * delta / t, 1e-6),
        "error_gate_m": max(RULE_ERROR_GATE * delta, 1e-6),
        "mass_gate_m_per_s2": RULE_MASS_GATE * wf * wf * delta,
        "mass_bounds_kg": (0.5 * m, 3.0 * m),
        "level_bounds": (0.25, 4.0),
        "offset_max_n": fc,
    }
