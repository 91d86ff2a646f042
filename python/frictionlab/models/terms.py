"""Friction that depends on where and when, around any model: :class:`WithTerms`.

``F = λ(t) F_model(v, z) + F₀ + δ_σ |v| + P(x)``:

* ``offset_n`` F₀: a constant force on the plant (a cable, an inclined axis), present at rest too;
  the friction must hold it. While moving, an asymmetric *Coulomb* level is the same constant
  (``F_C⁺ sgn⁺ − F_C⁻ sgn⁻ = F̄_C sgn v + (F_C⁺ − F_C⁻)/2``), so the offset is the one parameter for both.
* ``viscous_asymmetry_n_s_per_m`` δ_σ: the viscous level ``σ₂ + δ_σ`` forward, ``σ₂ − δ_σ`` backward.
* ``map_period_m`` L and a position map of that period (ripple, cogging, a screw's pitch error): a harmonic
  series of any order, ``map_cos_n`` a_k and ``map_sin_n`` b_k,
  ``P(x) = Σ_k a_k cos(2πk x/L) + b_k sin(2πk x/L)``; or a periodic table ``map_table_n`` of K ≥ 3 values
  at ``x_j = j L/K``, interpolated by the periodic Catmull-Rom cubic (it passes through every value and
  has a continuous slope: docs/models.md, "Terms"), not both.
* ``drift_amplitude`` A, ``drift_time_constant_s`` τ, ``drift_rate_per_s`` r: every friction level of the
  model scaled by ``λ(t) = 1 + A (1 − e^{−t/τ}) + r t`` (warm-up: A < 0; wear: r).

The wrapper keeps two states after the model's, the position and the time the terms see (named
``terms_x`` and ``terms_t`` in results), so every integrator, prescribed motion and the model-based
compensator run it unchanged and exactly (docs/models.md, "Terms").
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Dict, Tuple

import numpy as np

from .._convert import number, take, vector
from .._core import terms_parameters
from .._errors import InputError
from .friction import MODELS, Parameter, RegisteredModel

__all__ = ["Terms", "WithTerms", "TERMS_PARAMETERS", "harmonic_map", "table_map", "table_weights"]

#: The terms' parameters, from the core's list (their one home, units included).
TERMS_PARAMETERS: Tuple[Parameter, ...] = tuple(Parameter(*row) for row in terms_parameters())


def harmonic_map(cos_n, sin_n, x, period_m: float) -> np.ndarray:
    """``Σ_k a_k cos(2πk x/L) + b_k sin(2πk x/L)`` at ``x``."""
    w = 2.0 * np.pi * np.asarray(x, dtype=float) / period_m
    out = np.zeros_like(w)
    for k, (a, b) in enumerate(zip(cos_n, sin_n), start=1):
        out += a * np.cos(k * w) + b * np.sin(k * w)
    return out


def table_weights(u, k: int):
    """The periodic Catmull-Rom cubic's four weights and the indices they weigh, at ``u`` periods over a
    table of ``k`` points: ``(j, w)`` with ``j`` of shape (n, 4) (indices j−1 … j+2 modulo k) and ``w``
    the weights (the core's formula, ``frictionlab_core::friction::MapKind``)."""
    u = np.asarray(u, dtype=float)
    pos = (u - np.floor(u)) * k
    j0 = np.floor(pos)
    s = pos - j0
    j = (j0.astype(np.int64) % k)[:, None] + np.arange(-1, 3)[None, :]
    s2, s3 = s * s, s * s * s
    w = np.column_stack([0.5 * (-s + 2.0 * s2 - s3), 0.5 * (2.0 - 5.0 * s2 + 3.0 * s3),
                         0.5 * (s + 4.0 * s2 - 3.0 * s3), 0.5 * (s3 - s2)])
    return j % k, w


def table_map(values, u) -> np.ndarray:
    """The periodic table ``values`` interpolated at ``u`` periods (:func:`table_weights`)."""
    values = np.asarray(values, dtype=float)
    u = np.asarray(u, dtype=float)
    j, w = table_weights(u.ravel(), len(values))
    return (w * values[j]).sum(axis=1).reshape(u.shape)


@dataclass(frozen=True)
class Terms:
    """The terms' parameters (the module docs); every one 0 by default: no term."""

    offset_n: float = 0.0
    viscous_asymmetry_n_s_per_m: float = 0.0
    map_period_m: float = 0.0
    map_cos_n: Tuple[float, ...] = ()
    map_sin_n: Tuple[float, ...] = ()
    map_table_n: Tuple[float, ...] = ()
    drift_amplitude: float = 0.0
    drift_time_constant_s: float = 0.0
    drift_rate_per_s: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            object.__setattr__(self, f.name, vector(f.name, v) if isinstance(f.default, tuple) else number(f.name, v))

    def to_dict(self) -> Dict[str, object]:
        """The ``[friction.terms]`` table: the terms that are not 0."""
        return {f.name: (list(getattr(self, f.name)) if isinstance(f.default, tuple) else getattr(self, f.name))
                for f in fields(self) if getattr(self, f.name) != f.default}

    @classmethod
    def from_dict(cls, d, where: str = "parameters") -> "Terms":
        """A ``[friction.terms]`` table (every key optional; unknown keys are an error)."""
        take(d, {p.name for p in TERMS_PARAMETERS}, f"{where}: [friction.terms]")
        return cls(**d)

    def is_none(self) -> bool:
        """Whether every term is 0 (the model alone)."""
        return self == Terms()

    def map_at(self, x):
        """P(x) at positions ``x`` (numpy), as the core evaluates it (0 without a map)."""
        x = np.asarray(x, dtype=float)
        if self.map_table_n:
            return table_map(np.asarray(self.map_table_n), x / self.map_period_m)
        if self.map_cos_n:
            return harmonic_map(np.asarray(self.map_cos_n), np.asarray(self.map_sin_n), x, self.map_period_m)
        return np.zeros_like(x)


@dataclass(frozen=True)
class WithTerms(RegisteredModel):
    """``model`` with :class:`Terms` around it; a friction model wherever one is taken (a plant, prescribed
    motion, the model-based compensator, parameter files: ``[friction.terms]``).

    Examples
    --------
    >>> import frictionlab as fl
    >>> m = fl.WithTerms(fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=1.0), fl.Terms(offset_n=-0.5))
    >>> r = fl.simulate_motion(m, [0.0, 1.0], [0.0, 0.01])   # sliding forward at 1 cm/s
    >>> round(float(r.friction[-1]), 6)                        # F_C plus the offset
    0.5
    """

    model: RegisteredModel
    terms: Terms = field(default_factory=Terms)
    _handle: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.model, RegisteredModel) or isinstance(self.model, WithTerms):
            raise TypeError(f"invalid model = {self.model!r:.60}: expected one of "
                            f"{', '.join(c.__name__ for c in MODELS.values())}")
        if not isinstance(self.terms, Terms):
            raise TypeError(f"invalid terms = {self.terms!r:.60}: expected a frictionlab.Terms")
        t = self.terms
        if len(t.map_cos_n) != len(t.map_sin_n):
            raise InputError(f"invalid map_sin_n: {len(t.map_sin_n)} entries, map_cos_n has {len(t.map_cos_n)} "
                             f"(one of each per harmonic)")
        if t.map_table_n and t.map_cos_n:
            raise InputError(f"invalid map_table_n: {len(t.map_table_n)} points beside {len(t.map_cos_n)} harmonics; "
                             f"a map is a harmonic series or a table, not both")
        if t.map_table_n and len(t.map_table_n) < 3:
            raise InputError(f"invalid map_table_n: {len(t.map_table_n)} points; a periodic table needs K >= 3")
        object.__setattr__(self, "_handle", self.model._handle.with_terms(
            **{f.name: (list(getattr(t, f.name)) if isinstance(f.default, tuple) else getattr(t, f.name))
               for f in fields(t)}))

    @property
    def kind(self) -> str:  # type: ignore[override]
        """The model's kind."""
        return self.model.kind

    def steady_curve(self):
        """The model's steady curve (:meth:`RegisteredModel.steady_curve`); the terms are not in it."""
        return self.model.steady_curve()

    def parameters(self) -> Tuple[Parameter, ...]:  # type: ignore[override]
        """The model's parameters, then the terms'."""
        return self.model.parameters() + TERMS_PARAMETERS

    def to_dict(self) -> dict:
        """The model's ``[friction]`` table with its ``[friction.terms]`` in it."""
        d = self.model.to_dict()
        d["terms"] = self.terms.to_dict()
        return d

    @classmethod
    def from_dict(cls, f: dict, where: str = "parameters") -> "WithTerms":
        """A ``[friction]`` table with a ``[friction.terms]`` table in it."""
        rest = {k: v for k, v in f.items() if k != "terms"}
        model = MODELS[rest.get("model", "gms")].from_dict(rest, where)
        return cls(model, Terms.from_dict(f.get("terms", {}), where))
