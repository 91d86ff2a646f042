"""Friction models and the plant, as immutable, validated parameter objects.

Units are SI and appear in the field names. Every object is validated when it is made,
by the same Rust code that simulates it, so an invalid model cannot exist.

Examples
--------
>>> import frictionlab as fl
>>> plant = fl.Plant.paper()
>>> plant.friction.blocks
4
>>> fl.GMS(stiffness_n_per_m=[1e4], alpha=[0.9], c_n_per_s=24.0,
...        stribeck=fl.ExponentialStribeck.paper())
Traceback (most recent call last):
...
frictionlab.ParameterError: invalid sum(alpha) = 0.9: the fractions alpha_i must sum to 1
"""
from __future__ import annotations

from dataclasses import MISSING, dataclass, field, fields
from typing import ClassVar, Dict, Literal, Optional, Tuple, Union

import numpy as np

from .._convert import number, take, vector
from .._core import Friction, PlantModel, StribeckCurve, curve_parameters, model_parameters
from .._errors import InputError
from .axis import AXES, UNITS, Units

__all__ = ["ExponentialStribeck", "PolynomialStribeck", "GMS", "LuGre", "Dahl", "ElastoPlastic", "MaxwellSlip",
           "StaticFriction",
           "FrictionModel", "FRICTION_MODELS", "Plant", "Payload", "SLIP_LAWS"]

SLIP_LAWS = ("paper", "al-bender-2005")


@dataclass(frozen=True)
class ExponentialStribeck:
    """Eq. (5): ``s(v) = F_C + (F_S - F_C) exp(-(|v|/V_S)^sigma_S)``.

    Parameters
    ----------
    coulomb_n : float
        Coulomb friction F_C [N], > 0.
    static_n : float
        Static friction F_S [N], >= F_C.
    stribeck_velocity_m_per_s : float
        Stribeck velocity V_S [m/s], > 0.
    shape : float
        Shape factor sigma_S, > 0.

    Examples
    --------
    >>> s = ExponentialStribeck.paper()
    >>> float(s(0.0)), round(float(s(1.0)), 6)
    (1.05, 0.2)
    """

    coulomb_n: float
    static_n: float
    stribeck_velocity_m_per_s: float
    shape: float
    _handle: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        for f in fields(self):
            if f.init:
                object.__setattr__(self, f.name, number(f.name, getattr(self, f.name)))
        # validated by the core, which also evaluates the curve
        object.__setattr__(self, "_handle", StribeckCurve.exponential(
            self.coulomb_n, self.static_n, self.stribeck_velocity_m_per_s, self.shape))

    @classmethod
    def paper(cls) -> "ExponentialStribeck":
        """The paper's curve, eq. (46)."""
        return cls(coulomb_n=0.2, static_n=1.05, stribeck_velocity_m_per_s=98e-5, shape=0.78)

    def to_dict(self) -> dict:
        """The description the parameter files use."""
        return {"kind": "exponential", "coulomb_n": self.coulomb_n, "static_n": self.static_n,
                "stribeck_velocity_m_per_s": self.stribeck_velocity_m_per_s, "shape": self.shape}

    def __call__(self, speed_m_per_s):
        """Evaluate s at the given speed(s) (the sign of v is ignored)."""
        return _evaluate(self, speed_m_per_s)


@dataclass(frozen=True)
class PolynomialStribeck:
    """Eq. (12): ``s*(v) = sum_j beta_j |v|^(j-1)``, linear in its parameters.

    Parameters
    ----------
    coefficients : sequence of float
        beta_1 ... beta_n (beta_1 in N, beta_j in N (s/m)^(j-1)).
    speed_limits_m_per_s : (float, float), optional
        The fit interval Omega. When given, |v| is clamped to it before evaluation, so the
        curve is constant outside it (a fitted polynomial soon changes sign outside Omega).

    Examples
    --------
    >>> s = PolynomialStribeck([1.0, -100.0], speed_limits_m_per_s=(0.0, 5e-3))
    >>> float(s(1e-3)), float(s(1.0))
    (0.9, 0.5)
    """

    coefficients: Tuple[float, ...]
    speed_limits_m_per_s: Optional[Tuple[float, float]] = None
    _handle: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "coefficients", vector("coefficients", self.coefficients))
        lim = self.speed_limits_m_per_s
        if lim is not None:
            lim = vector("speed_limits_m_per_s", lim)
            if len(lim) != 2:
                raise InputError(f"invalid speed_limits_m_per_s = {lim!r}: expected (low, high)")
            object.__setattr__(self, "speed_limits_m_per_s", lim)
        object.__setattr__(self, "_handle", StribeckCurve.polynomial(list(self.coefficients), lim))

    @property
    def order(self) -> int:
        """n, the number of coefficients."""
        return len(self.coefficients)

    def to_dict(self) -> dict:
        """The description the parameter files use."""
        lim = None if self.speed_limits_m_per_s is None else tuple(self.speed_limits_m_per_s)
        return {"kind": "polynomial", "coefficients": list(self.coefficients), "speed_limits_m_per_s": lim}

    def __call__(self, speed_m_per_s):
        """Evaluate s* at the given speed(s) (the sign of v is ignored)."""
        return _evaluate(self, speed_m_per_s)


Stribeck = Union[ExponentialStribeck, PolynomialStribeck]


def _evaluate(curve, speed):
    arr = np.asarray(speed, dtype=float)
    out = curve._handle.eval(np.ascontiguousarray(arr.ravel()))
    return out.reshape(arr.shape) if arr.ndim else out[0]


@dataclass(frozen=True)
class Parameter:
    """One parameter of a friction model as the core lists it: the parameter files' key, its SI unit
    ("1": dimensionless), what it is, its shape ("scalar", "per-element", "curve", "choice") and
    whether a parameter file must give it."""

    name: str
    unit: str
    description: str
    shape: str
    required: bool
    #: A choice's names (the first the default); empty for the other shapes.
    choices: Tuple[str, ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "choices", tuple(self.choices))


#: Every model's parameters, from the core's lists (their one home, units included): kind -> tuple.
MODEL_PARAMETERS: Dict[str, Tuple[Parameter, ...]] = {
    kind: tuple(Parameter(*row) for row in rows) for kind, rows in model_parameters()}
#: The exponential Stribeck curve's parameters.
CURVE_PARAMETERS: Tuple[Parameter, ...] = tuple(Parameter(*row) for row in curve_parameters())


def stribeck_from_dict(s, where: str, default=None):
    """A ``[friction.stribeck]`` table as a curve. With ``default`` (an exponential curve) its keys are
    optional, taken from ``default`` where left out; without, every key of the kind is required."""
    if s is None:
        return default
    kind = s.get("kind", "exponential") if isinstance(s, dict) else None
    if kind == "exponential":
        names = [p.name for p in CURVE_PARAMETERS]
        take(s, {"kind", *names}, f"{where}: [friction.stribeck]")
        if default is None:
            missing = [k for k in names if k not in s]
            if missing:
                raise InputError(f"invalid {where}: [friction.stribeck] needs {missing[0]!r} for this model")
        return ExponentialStribeck(**{k: s.get(k, getattr(default, k, None)) for k in names})
    if kind == "polynomial":
        take(s, {"kind", "coefficients", "speed_limits_m_per_s"}, f"{where}: [friction.stribeck]")
        if "coefficients" not in s:
            raise InputError(f"invalid {where}: [friction.stribeck] of kind 'polynomial' needs 'coefficients'")
        return PolynomialStribeck(s["coefficients"], s.get("speed_limits_m_per_s"))
    raise InputError(f"invalid {where}: [friction.stribeck] kind = {kind!r}; expected 'exponential' or 'polynomial'")


def core_values(obj, parameters) -> Tuple[dict, dict]:
    """``obj``'s fields named as ``parameters`` (the core's list of a model or a controller), each
    checked by its parameter's shape: ``(checked, values)``, the fields as checked (a tuple of floats,
    a float) and what the core's constructor reads (a list, a curve's handle, a choice's name). A
    field that is None is left out of both (the core's neutral value)."""
    checked, values = {}, {}
    for p in parameters:
        v = getattr(obj, p.name)
        if v is None:
            continue
        if p.shape == "per-element":
            checked[p.name] = vector(p.name, v)
            values[p.name] = list(checked[p.name])
        elif p.shape == "curve":
            _check_stribeck(v)
            values[p.name] = v._handle
        elif p.shape == "choice":
            if v not in p.choices:
                raise InputError(f"invalid {p.name} = {v!r}: expected one of {p.choices}")
            values[p.name] = v
        else:
            checked[p.name] = values[p.name] = number(p.name, v)
    return checked, values


class RegisteredModel:
    """What every model class of the registry carries besides its fields: its ``kind`` (the parameter
    files' ``model = ...``), its parameters (:data:`MODEL_PARAMETERS`), its parameter-file table
    (:meth:`from_dict`, :meth:`to_dict`); how it is identified is not its own business (its search space
    is :data:`frictionlab.model_selection.SEARCH_SPACES`'s, keyed by its kind)."""

    kind: ClassVar[str]
    #: Whether the model has a number of elements (compare-models fits one per count).
    ELEMENTS: ClassVar[bool] = False

    @classmethod
    def parameters(cls) -> Tuple[Parameter, ...]:
        """The model's parameters, with their units, in the order parameter files write them."""
        return MODEL_PARAMETERS[cls.kind]

    def __post_init__(self):
        """Each field checked by its parameter's shape (and kept as checked), then the core's model
        built from them by the one constructor of the registry (``Friction.of_kind``)."""
        checked, values = core_values(self, self.parameters())
        for name, v in checked.items():
            object.__setattr__(self, name, v)
        object.__setattr__(self, "_handle", Friction.of_kind(self.kind, values))

    def to_dict(self) -> dict:
        """The ``[friction]`` table of a parameter file."""
        d = {"model": self.kind}
        for p in self.parameters():
            v = getattr(self, p.name)
            if v is None:
                continue
            if p.shape == "curve":
                v = {k: x for k, x in v.to_dict().items() if x is not None}
            elif p.shape == "per-element":
                v = list(v)
            d[p.name] = v
        return d

    @classmethod
    def from_dict(cls, f: dict, where: str = "parameters"):
        """The model of a ``[friction]`` table: every required key present, no unknown one; an
        optional one left out takes the class's default (0 for a viscous term)."""
        ps = cls.parameters()
        take(f, {"model", *(p.name for p in ps)}, f"{where}: [friction] (model {cls.kind!r})")
        missing = [p.name for p in ps if p.required and p.name not in f]
        if missing:
            raise InputError(f"invalid {where}: [friction] with model = {cls.kind!r} needs {missing[0]!r}")
        defaults = {fl.name: fl.default for fl in fields(cls) if fl.init and fl.default is not MISSING}
        kw = {}
        for p in ps:
            if p.name in f:
                kw[p.name] = stribeck_from_dict(f[p.name], where) if p.shape == "curve" else f[p.name]
            elif p.name not in defaults:
                kw[p.name] = 0.0
        return cls(**kw)

    def steady_curve(self):
        """``(curve, viscous)``: the model's friction in steady sliding, ``s(|v|) sgn v + σ₂ v`` (what a
        static feed-forward of it uses). The models with a Stribeck curve give theirs; Dahl and
        Maxwell-slip override."""
        return self.stribeck, self.viscous_n_s_per_m



@dataclass(frozen=True)
class GMS(RegisteredModel):
    """The generalized Maxwell-slip model, eqs. (2)-(4).

    Parameters
    ----------
    stiffness_n_per_m : sequence of float
        k_i of each elementary block [N/m], > 0.
    alpha : sequence of float
        alpha_i, > 0, summing to 1 (within 1e-9).
    c_n_per_s : float
        C, the frictional-lag constant of the slip law [N/s], > 0.
    stribeck : ExponentialStribeck or PolynomialStribeck
        The Stribeck curve s(v).
    viscous_n_s_per_m : float, default 0
        Optional viscous term added to the total friction (the paper has none).
    slip_law : {"paper", "al-bender-2005"}
        Eq. (4) ``dF_i/dt = C (alpha_i sgn v - F_i/s)``, or Al-Bender et al. (2005)
        ``dF_i/dt = sgn(v) C (1 - F_i/(alpha_i s(v)))`` with their signed ``s(v) = sgn(v) s(|v|)``,
        i.e. ``C (sgn v - F_i/(alpha_i s))``: the same steady state, time constant ``alpha_i s/C``.
    """

    stiffness_n_per_m: Tuple[float, ...]
    alpha: Tuple[float, ...]
    c_n_per_s: float
    stribeck: Stribeck
    viscous_n_s_per_m: float = 0.0
    slip_law: Literal["paper", "al-bender-2005"] = "paper"
    _handle: object = field(init=False, repr=False, compare=False)

    @classmethod
    def paper(cls) -> "GMS":
        """The paper's friction, eqs. (46)-(47)."""
        return cls(stiffness_n_per_m=(1.0e4, 0.7e4, 0.5e4, 0.3e4), alpha=(0.25,) * 4, c_n_per_s=24.0,
                   stribeck=ExponentialStribeck.paper())

    @property
    def blocks(self) -> int:
        """N, the number of elementary blocks."""
        return len(self.stiffness_n_per_m)

    kind = "gms"

    ELEMENTS = True

    @classmethod
    def from_dict(cls, f: dict, where: str = "parameters") -> "GMS":
        """A ``[friction]`` table of GMS: every key optional, the paper's value where left out."""
        paper = cls.paper()
        take(f, {"model", *(p.name for p in cls.parameters())}, f"{where}: [friction]")
        kw = {p.name: f.get(p.name, getattr(paper, p.name)) for p in cls.parameters() if p.name != "stribeck"}
        return cls(stribeck=stribeck_from_dict(f.get("stribeck"), where, paper.stribeck), **kw)



def _check_stribeck(curve):
    if not isinstance(curve, (ExponentialStribeck, PolynomialStribeck)):
        raise InputError(f"invalid stribeck = {curve!r:.60}: expected ExponentialStribeck or PolynomialStribeck")


def _benchmark_curve() -> "ExponentialStribeck":
    """The 1995 benchmark's g(v): F_C = 1 N, F_S = 1.5 N, v_s = 1 mm/s, shape 2."""
    return ExponentialStribeck(coulomb_n=1.0, static_n=1.5, stribeck_velocity_m_per_s=1e-3, shape=2.0)


@dataclass(frozen=True)
class LuGre(RegisteredModel):
    """The LuGre model (Canudas de Wit, Olsson, Åström & Lischinsky, IEEE TAC 40(3), 1995).

    ``dz/dt = v - sigma0 |v| z / g(v)``, ``F = sigma0 z + sigma1(v) dz/dt + sigma2 v``, with g the
    Stribeck curve. With ``micro_damping_velocity_m_per_s = v_d`` the micro-damping is
    ``sigma1 exp(-(v/v_d)^2)`` (Åström & Canudas de Wit, IEEE Control Systems Magazine 28(6), 2008),
    which makes the model passive; without it sigma1 is constant, as in 1995.

    Examples
    --------
    >>> import frictionlab as fl
    >>> m = fl.LuGre.benchmark()
    >>> m.sigma0_n_per_m, round(m.sigma1_n_s_per_m, 1), m.stribeck.static_n
    (100000.0, 316.2, 1.5)
    """

    sigma0_n_per_m: float
    sigma1_n_s_per_m: float
    viscous_n_s_per_m: float
    stribeck: Stribeck
    micro_damping_velocity_m_per_s: Optional[float] = None
    _handle: object = field(init=False, repr=False, compare=False)

    kind = "lugre"


    @classmethod
    def benchmark(cls) -> "LuGre":
        """The 1995 paper's parameters: sigma0 = 1e5 N/m, sigma1 = sqrt(1e5) N s/m, sigma2 = 0.4 N s/m,
        F_C = 1 N, F_S = 1.5 N, v_s = 1e-3 m/s (g with shape 2)."""
        return cls(sigma0_n_per_m=1e5, sigma1_n_s_per_m=1e5 ** 0.5, viscous_n_s_per_m=0.4,
                   stribeck=_benchmark_curve())


@dataclass(frozen=True)
class Dahl(RegisteredModel):
    """The Dahl model (Dahl 1968; exponent 1), bristle form: ``dz/dt = v - sigma0 |v| z / F_C``,
    ``F = sigma0 z + sigma2 v`` (sigma2 optional; Dahl has none). No stiction, no Stribeck effect;
    rate-independent hysteresis.

    Examples
    --------
    >>> import frictionlab as fl
    >>> fl.Dahl(sigma0_n_per_m=1e5, coulomb_n=1.0).kind
    'dahl'
    """

    sigma0_n_per_m: float
    coulomb_n: float
    viscous_n_s_per_m: float = 0.0
    _handle: object = field(init=False, repr=False, compare=False)

    kind = "dahl"

    def steady_curve(self):
        """A constant curve at F_C (Dahl has no Stribeck effect), and the viscous level."""
        fc = self.coulomb_n
        return ExponentialStribeck(coulomb_n=fc, static_n=fc, stribeck_velocity_m_per_s=1.0, shape=1.0), \
            self.viscous_n_s_per_m



@dataclass(frozen=True)
class ElastoPlastic(RegisteredModel):
    """The elasto-plastic model (Dupont, Hayward, Armstrong & Altpeter, IEEE TAC 47(5), 2002).

    ``dz/dt = v (1 - alpha(z, v) sigma0 z sgn(v) / g(v))``, ``F = sigma0 z + sigma1 dz/dt + sigma2 v``;
    alpha = 0 below the breakaway deflection z_ba (purely elastic presliding, no drift) and when
    unloading, 1 beyond ``z_max = g(v)/sigma0``, a smooth sine blend between. Requires
    ``0 <= z_ba < min g / sigma0``.
    """

    sigma0_n_per_m: float
    sigma1_n_s_per_m: float
    viscous_n_s_per_m: float
    breakaway_deflection_m: float
    stribeck: Stribeck
    _handle: object = field(init=False, repr=False, compare=False)

    kind = "elasto-plastic"



@dataclass(frozen=True)
class MaxwellSlip(RegisteredModel):
    """The Maxwell-slip model (Lampaert, Al-Bender & Swevers 2003; Iwan 1966): elements of stiffness
    k_i and constant slip threshold W_i in parallel. An element sticks (``dF_i/dt = k_i v``) until
    ``|F_i| = W_i``, then slides with ``F_i = ±W_i`` until the motion reverses; ``F = sum F_i + sigma2 v``.

    Examples
    --------
    >>> import frictionlab as fl
    >>> fl.MaxwellSlip(stiffness_n_per_m=[1e4, 5e3], thresholds_n=[0.2, 0.3]).elements
    2
    """

    stiffness_n_per_m: Tuple[float, ...]
    thresholds_n: Tuple[float, ...]
    viscous_n_s_per_m: float = 0.0
    _handle: object = field(init=False, repr=False, compare=False)

    kind = "maxwell-slip"

    ELEMENTS = True

    def steady_curve(self):
        """A constant curve at the thresholds' sum (every element sliding), and the viscous level."""
        w = float(sum(self.thresholds_n))
        return ExponentialStribeck(coulomb_n=w, static_n=w, stribeck_velocity_m_per_s=1.0, shape=1.0), \
            self.viscous_n_s_per_m


    @property
    def elements(self) -> int:
        """N, the number of elasto-slide elements."""
        return len(self.stiffness_n_per_m)


@dataclass(frozen=True)
class StaticFriction(RegisteredModel):
    """The static model with true stiction (Armstrong-Hélouvry et al., Automatica 30(7), 1994): sliding,
    ``F = s(|v|) sgn(v) + sigma2 v``; stuck, the body is held by whatever force it takes up to
    ``F_S = s(0)``: breakaway where the applied force reaches F_S and the stop where v reaches zero
    with the force within F_S are located as events (no Karnopp band). Under prescribed motion a stuck
    body's friction is indeterminate and reported as 0.

    Examples
    --------
    >>> import frictionlab as fl
    >>> m = fl.StaticFriction(stribeck=fl.ExponentialStribeck(1.0, 1.5, 1e-3, 2.0))
    >>> r = fl.simulate(fl.Plant(1.0, m), 1.49, t_end_s=1.0)   # below F_S: it does not move
    >>> float(abs(r.x).max()), float(r.friction[-1])
    (0.0, 1.49)
    """

    stribeck: Stribeck
    viscous_n_s_per_m: float = 0.0
    _handle: object = field(init=False, repr=False, compare=False)

    kind = "static"



FrictionModel = Union[GMS, LuGre, Dahl, ElastoPlastic, MaxwellSlip, StaticFriction]
#: Every friction model class, in the order parameter files and comparisons list them: the Python side
#: of the model registry (tests check it against the core's).
FRICTION_MODELS = (GMS, LuGre, Dahl, ElastoPlastic, MaxwellSlip, StaticFriction)
#: kind -> class.
MODELS: Dict[str, type] = {c.kind: c for c in FRICTION_MODELS}


@dataclass(frozen=True)
class Payload:
    """A payload change: from ``time_s`` on the plant's mass is ``mass_kg + added_mass_kg`` (negative:
    a load put down), in closed loop (``track``, sweeps; an open-loop ``simulate`` holds the mass fixed
    and refuses one). Position, velocity and the friction states are continuous there (the load is
    taken on at the axis' own speed); the run splits its integration step at ``time_s``, which must
    lie inside the run.

    Examples
    --------
    >>> import frictionlab as fl
    >>> p = fl.Plant(1.0, fl.GMS.paper(), payload=fl.Payload(time_s=2.0, added_mass_kg=0.5))
    >>> p.mass_at(1.0), p.mass_at(2.0)
    (1.0, 1.5)
    """

    time_s: float
    added_mass_kg: float

    def __post_init__(self):
        object.__setattr__(self, "time_s", number("payload time_s", self.time_s))
        object.__setattr__(self, "added_mass_kg", number("payload added_mass_kg", self.added_mass_kg))


@dataclass(frozen=True)
class Plant:
    """A mass under friction, eq. (1): ``m x'' = u - F_f``.

    Parameters
    ----------
    mass_kg : float
        m [kg], > 0.
    friction : GMS, LuGre, Dahl, ElastoPlastic, MaxwellSlip or StaticFriction, or a WithTerms of one
        The friction model.
    payload : Payload, optional
        A change of the mass during the run.
    axis : {"linear", "rotary"}
        What the numbers mean: linear (m, N, kg: the names' units) or rotary (rad, N·m, kg·m²: the same
        equations, ``J θ'' = τ − T_f``; parameter files name the fields in rotary units, docs/parameters.md).
    """

    mass_kg: float
    friction: FrictionModel
    payload: Optional[Payload] = None
    axis: str = "linear"
    _handle: object = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if self.axis not in AXES:
            raise InputError(f"invalid axis = {self.axis!r}: expected one of {', '.join(AXES)}")
        object.__setattr__(self, "mass_kg", number("mass_kg", self.mass_kg))
        if not isinstance(self.friction, RegisteredModel):
            raise TypeError(f"invalid friction = {self.friction!r:.80}: expected one of "
                            f"{', '.join(c.__name__ for c in FRICTION_MODELS)} (or a WithTerms of one)")
        if self.payload is not None and not isinstance(self.payload, Payload):
            raise TypeError(f"invalid payload = {self.payload!r:.80}: expected a Payload")
        payload = None if self.payload is None else (self.payload.time_s, self.payload.added_mass_kg)
        object.__setattr__(self, "_handle", PlantModel(self.mass_kg, self.friction._handle, payload))

    def mass_at(self, t_s: float) -> float:
        """The mass at time ``t_s`` [kg]."""
        p = self.payload
        return self.mass_kg + p.added_mass_kg if p is not None and t_s >= p.time_s else self.mass_kg

    @classmethod
    def paper(cls) -> "Plant":
        """The paper's plant: m = 1 kg and the friction of eqs. (46)-(47)."""
        return cls(mass_kg=1.0, friction=GMS.paper())

    @property
    def units(self) -> Units:
        """The names and units of the plant's quantities on its axis (:data:`frictionlab.models.axis.UNITS`)."""
        return UNITS[self.axis]


def check_registered_friction(friction) -> None:
    """A TypeError unless ``friction`` is a model of the registry (or a WithTerms of one)."""
    if not isinstance(friction, RegisteredModel):
        raise TypeError(f"invalid friction = {friction!r:.60}: expected one of "
                        f"{', '.join(c.__name__ for c in FRICTION_MODELS)} (or a WithTerms of one)")
