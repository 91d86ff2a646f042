"""Identification of a stage's record ``t,x,u`` by its inverse dynamics, for every friction model.

A real stage's record holds the encoder position and the force the drive applied, nothing else: no
friction sensor, a mass known roughly, closed-loop excitation. The model is the inverse dynamics of a
mass under friction,

    u = m ẍ + F_θ(x) + σ₂ ẋ + δ_σ |ẋ| + F₀ + P(x),

with F_θ the friction model driven by the measured motion (its viscous term written apart) and the
terms of :class:`frictionlab.Terms` (viscous asymmetry δ_σ, offset F₀, position map P). The method:

1. the signals by the EMPS benchmark's protocol (:func:`frictionlab.identify.protocol.protocol`): x through a
   4th-order Butterworth low-pass by MATLAB's ``filtfilt``, ẋ and ẍ by central differences, the first
   samples dropped; every column below decimated by MATLAB's ``decimate`` (the residual is taken at
   the decimated rate, as the benchmark takes it). The friction model is driven by the *filtered*
   position, linear between samples (its exact per-segment solution), over the whole record, so its
   memory is continuous across the training and held-out blocks;
2. the parameters that enter linearly (m, σ₂, δ_σ, F₀, the map's coefficients) are least squares for
   each candidate θ (variable projection): the search runs over the model's own nonlinear parameters
   alone, by bounded trust-region least squares (scipy) with a finite-difference Jacobian from one
   parallel batch, from the model class's starting points;
3. bounds from physics, not from the optimiser's convenience (an unbounded GMS drove its slip
   constant C to 0.014 N/s on EMPS: a memory of minutes that explains the estimation set and nothing
   else): GMS's slip time constant s(v)/C (eq. 4) between one sample period and a tenth of the
   record; every other bound is the model class's search space (docs/emps.md). The mass and the
   viscous level are kept ≥ 0 (bounded linear least squares);
4. uncertainty: of the linear parameters as the benchmark states it, ``σ̂² (WᵀW)⁻¹`` on the decimated
   regressors (conditional on θ); of the model's own parameters from the variable-projection
   Jacobian, ``σ̂² (JᵀJ)⁺`` (their marginal covariance), mapped to each parameter by the delta method;
   95% intervals ±1.96 σ. Statistical only: the residual's correlation and a bias of the model are
   not in them.

Terms (``terms=``): ``viscous`` (σ₂), ``asymmetry`` (δ_σ and the constant: while moving, asymmetric
Coulomb levels *are* a constant, ``F_C⁺ sgn⁺ − F_C⁻ sgn⁻ = F̄_C sgn ẋ + (F_C⁺ − F_C⁻)/2``, so an
asymmetry fit carries one constant that is both), ``offset`` (the constant F₀ alone; with
``asymmetry`` it is the same column, never fitted twice), ``position-map`` (``map_harmonics`` cosines
and sines over ``map_period_m``, by default the record's stroke).
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from .._core import simulate_motion
from .._errors import InputError
from ..io.files import plant_to_dict
from ..models.friction import MODELS, Plant
from ..models.terms import Terms, WithTerms
from .engine import fd_jacobian, least_squares_fit, run_models
from .metrics import relerr
from .protocol import Protocol, protocol
from .record import Record
from .result import Fit, interval95
from .spaces import read_off, search_space

__all__ = ["TERM_NAMES", "InverseFit", "identify_inverse", "predict_force", "Prediction"]

#: The terms ``identify_inverse`` can fit, by their command-line names.
TERM_NAMES = ("viscous", "asymmetry", "offset", "position-map")
#: The harmonics of a position map when not given.
DEFAULT_HARMONICS = 3


def _check_terms(terms) -> Tuple[str, ...]:
    if isinstance(terms, str):
        terms = [s for s in terms.split(",") if s.strip()]
    out = []
    for s in terms:
        s = s.strip()
        if s not in TERM_NAMES:
            raise InputError(f"invalid terms: {s!r}; expected a comma-separated list of {', '.join(TERM_NAMES)}")
        if s not in out:
            out.append(s)
    return tuple(out)


def drive_position(p: Protocol) -> np.ndarray:
    """The position a model is driven by: the protocol's filtered position half a sample ahead,
    ``(x_k + x_{k+1})/2`` (extrapolated at the last sample). A model driven by samples, linear between
    them, sees at t_k the velocity of the segment that ends there; half a sample ahead, that velocity
    is the protocol's central difference ``(x_{k+1} − x_{k−1})/2T`` and the friction is centred on
    t_k as the protocol's acceleration is (the protocol is zero-phase throughout). Driven by the
    samples themselves, every model lagged by half a sample and fitted 0.05 to 0.1 points of relerr
    worse on EMPS."""
    x = np.asarray(p.x, dtype=float)
    out = np.empty_like(x)
    out[:-1] = 0.5 * (x[:-1] + x[1:])
    out[-1] = x[-1] + 0.5 * (x[-1] - x[-2])
    return out


def drive(p: Protocol) -> Tuple[np.ndarray, np.ndarray]:
    """The motion a model is run on: :func:`drive_position` at the protocol's times, with one sample
    more in front, a sample period earlier on the first segment's line, so that the first sample
    already has its velocity (a model's motion starts at rest: without it the first sample's friction
    is its rest value, a spike that decimation spreads over its neighbours: +0.1 point of relerr for
    the baseline). The run's first value is dropped (:func:`_after_lead`)."""
    x = drive_position(p)
    t = np.ascontiguousarray(p.t, dtype=float)
    h = t[1] - t[0]
    return np.concatenate([[t[0] - h], t]), np.concatenate([[x[0] - (x[1] - x[0])], x])


def _after_lead(F) -> np.ndarray:
    """A run on :func:`drive` without its lead sample."""
    return np.asarray(F)[1:]


def motion_velocity(p: Protocol) -> np.ndarray:
    """The velocity a model run on :func:`drive` sees at each sample (the segment's that ends there):
    what its viscous terms multiply in a prediction."""
    t, x = drive(p)
    return np.diff(x) / np.diff(t)


def _linear_columns(p: Protocol, terms, period_m: float, harmonics: int):
    """(names, full-rate columns) of the parameters that enter linearly; the viscous ones on the
    model's own velocity (:func:`motion_velocity`), so a prediction reproduces the fit exactly."""
    names, cols = ["mass_kg"], [p.a]
    v = motion_velocity(p)
    if "viscous" in terms:
        names.append("viscous_n_s_per_m")
        cols.append(v)
    if "asymmetry" in terms:
        names.append("viscous_asymmetry_n_s_per_m")
        cols.append(np.abs(v))
    if "asymmetry" in terms or "offset" in terms:
        names.append("offset_n")
        cols.append(np.ones_like(p.v))
    if "position-map" in terms:
        w = 2.0 * math.pi * drive_position(p) / period_m
        for k in range(1, harmonics + 1):
            names.append(f"map_cos_n[{k - 1}]")
            cols.append(np.cos(k * w))
        for k in range(1, harmonics + 1):
            names.append(f"map_sin_n[{k - 1}]")
            cols.append(np.sin(k * w))
    return names, cols


@dataclass(frozen=True)
class InverseFit(Fit):
    """An identification from ``t,x,u`` (:func:`identify_inverse`).

    Attributes
    ----------
    plant : Plant
        The identified mass and friction (a :class:`WithTerms` when a term other than the viscous one
        is fitted); what ``predict``, ``simulate --params`` and ``track --friction-params`` load.
    linear : dict
        The linearly entering parameters (``mass_kg``, ``viscous_n_s_per_m``, ...), and ``std`` their
        standard deviations, ``intervals`` their 95% intervals.
    relerr_percent, relerr_heldout_percent : float, float or None
        ``100 ‖y − ŷ‖/‖y‖`` on the decimated force, on the training rows and on the held-out rows.
    parameters : int
        Every fitted parameter (the model's searched ones and the linear ones).
    """

    plant: Plant
    model_name: str
    terms: Tuple[str, ...]
    linear: Dict[str, float]
    std: Dict[str, float]
    relerr_percent: float
    relerr_heldout_percent: Optional[float]
    parameters: int
    evaluations: int
    seconds: float
    protocol_options: Dict[str, object] = field(default_factory=dict)
    #: the decimated force of the whole record and the fit's prediction of it
    decimated_force: np.ndarray = field(default=None, repr=False, compare=False)
    decimated_prediction: np.ndarray = field(default=None, repr=False, compare=False)
    #: which decimated samples the fit used (all without a held-out block)
    train_rows: np.ndarray = field(default=None, repr=False, compare=False)
    #: the model's searched parameters (``stiffness_n_per_m[0]``, ``stribeck.coulomb_n``, ...) and their
    #: standard deviations (the variable-projection Jacobian, the delta method)
    model_values: Dict[str, float] = field(default_factory=dict)
    model_std: Dict[str, float] = field(default_factory=dict)

    @property
    def mass_kg(self) -> float:
        """The identified mass [kg]."""
        return self.plant.mass_kg

    @property
    def intervals(self) -> Dict[str, Tuple[float, float]]:
        """95% intervals of every fitted parameter, ±1.96 standard deviations: the linear ones and the
        model's (``model_values``)."""
        out = {k: interval95(v, self.std[k]) for k, v in self.linear.items()}
        out.update({k: interval95(v, self.model_std[k]) for k, v in self.model_values.items()})
        return out

    def to_dict(self) -> dict:
        """The parameter file (layout 1) with the fit's figures under ``fit`` (docs/parameters.md)."""

        d = plant_to_dict(self.plant)
        d["fit"] = {"method": "inverse-dynamics", "model": self.model_name, "terms": list(self.terms),
                    "relerr_percent": self.relerr_percent, "relerr_heldout_percent": self.relerr_heldout_percent,
                    "parameters": self.parameters, "evaluations": self.evaluations, "seconds": self.seconds,
                    "linear": self.linear, "std": self.std, "model_parameters": self.model_values,
                    "model_std": self.model_std,
                    "intervals": {k: list(v) for k, v in self.intervals.items()},
                    "protocol": self.protocol_options}
        return d


class _Problem:
    """The decimated regression of one record: the force, the linear columns, the train/held-out rows."""

    def __init__(self, p: Protocol, terms, period_m, harmonics, train_fraction):
        self.p = p
        self.names, cols = _linear_columns(p, terms, period_m, harmonics)
        self.W = np.column_stack([p.decimated(c) for c in cols])
        self.y = p.decimated(p.u)
        self.train = (np.ones(len(self.y), dtype=bool) if train_fraction is None
                      else p.train_rows(train_fraction))
        self.test = ~self.train
        lo = np.full(len(self.names), -np.inf)
        for i, name in enumerate(self.names):
            if name in ("mass_kg", "viscous_n_s_per_m"):
                lo[i] = 0.0
        self.lo = lo

    def solve(self, Fd):
        """The linear parameters for the friction ``Fd`` (decimated): (beta, residual on the train rows)."""
        from scipy.optimize import lsq_linear

        y = self.y - Fd
        W, r = self.W[self.train], y[self.train]
        beta, *_ = np.linalg.lstsq(W, r, rcond=None)
        if np.any(beta < self.lo):
            beta = lsq_linear(W, r, bounds=(self.lo, np.full_like(self.lo, np.inf))).x
        return beta, r - W @ beta


def _fixed_viscous(space, probe):
    """Indices of the space's coordinates that move only the model's viscous term (fitted linearly here)."""
    base = space.model(probe)
    out = []
    for i in range(space.dim):
        q = probe.copy()
        q[i] += 0.5
        try:
            m = space.model(q)
        except (ValueError, InputError):
            continue
        if m.viscous_n_s_per_m != base.viscous_n_s_per_m and dataclasses.replace(m, viscous_n_s_per_m=0.0) == \
                dataclasses.replace(base, viscous_n_s_per_m=0.0):
            out.append(i)
    return out


class _Reduced:
    """A model class's search space without its viscous coordinate(s), with physical bounds for GMS."""

    def __init__(self, space, kind: str, p: Protocol, record_s: float):
        self.space = space
        g0 = space.guesses[0]
        self.fixed = _fixed_viscous(space, g0)
        self.free = [i for i in range(space.dim) if i not in self.fixed]
        self.base = g0.copy()
        self.base[self.fixed] = space.lo[self.fixed]
        lo, hi = space.lo.copy(), space.hi.copy()
        if kind == "gms":
            # log C: the slip time constant s(v)/C between a sample period and a tenth of the record,
            # s(v) between the curve's lowest and highest guesses of the level
            n = space.n
            fc = min(math.exp(g[2 * n]) for g in space.guesses)
            fs = max(math.exp(g[2 * n]) + math.exp(g[2 * n + 1]) for g in space.guesses)
            lo[2 * n - 1] = math.log(fs / (0.1 * record_s))
            hi[2 * n - 1] = math.log(fc / p.period_s)
        self.lo, self.hi = lo[self.free], hi[self.free]
        self.dim = len(self.free)
        self.guesses = [np.clip(np.asarray(g, float)[self.free], self.lo, self.hi) for g in space.guesses]

    def full(self, q):
        p = self.base.copy()
        p[self.free] = q
        return p

    def model(self, q):
        return dataclasses.replace(self.space.model(self.full(q)), viscous_n_s_per_m=0.0)


#: The elasto-plastic blend's sub-step (its rate times the step) while an identification searches: 0.5
#: rather than the default 0.05 cuts a run on EMPS from 2.7 s to 0.1 s; its force differs by far less
#: than the fit's residual, and the result is evaluated at the default.
SEARCH_RATE_STEP = 0.5


def identify_inverse(data: Record, *, model: str = "static", blocks: Optional[int] = None,
                     terms: Sequence[str] = ("viscous", "offset"), train_fraction: Optional[float] = None,
                     map_period_m: Optional[float] = None, map_harmonics: int = DEFAULT_HARMONICS,
                     max_nfev: int = 30, **protocol_options) -> InverseFit:
    """Identify ``model`` (a model registry's name; ``blocks`` elements for GMS and Maxwell-slip) and
    the mass from ``data``'s ``t,x,u`` by its inverse dynamics (the module docs). ``terms``: which of
    :data:`TERM_NAMES` the fit uses. ``train_fraction``: fit on the decimated samples with
    ``t < t₀ + train_fraction (t_end − t₀)`` and score the rest (held out). ``protocol_options``:
    :func:`frictionlab.identify.protocol.protocol`'s (``cutoff_hz``, ``drop``, ``decimation``)."""
    start = time.perf_counter()
    if model not in MODELS:
        raise InputError(f"invalid model = {model!r}: expected one of {', '.join(MODELS)}")
    cls = MODELS[model]
    if cls.ELEMENTS:
        if blocks is None or int(blocks) < 1:
            raise InputError(f"invalid blocks = {blocks!r}: the {model} model needs its number of elements (>= 1)")
        blocks = int(blocks)
    terms = _check_terms(terms)
    if data.u is None:
        raise InputError("invalid data: no force u to identify from")
    if train_fraction is not None and not (0.0 < train_fraction < 1.0):
        raise InputError(f"invalid train_fraction = {train_fraction!r}: it must be in (0, 1)")
    if not (isinstance(map_harmonics, int) and 1 <= map_harmonics <= 8):
        raise InputError(f"invalid map_harmonics = {map_harmonics!r}: a whole number from 1 to 8")
    p = protocol(data, **protocol_options)
    period_m = float(np.ptp(p.x)) if map_period_m is None else float(map_period_m)
    if not (math.isfinite(period_m) and period_m > 0):
        raise InputError(f"invalid map_period_m = {map_period_m!r}: it must be > 0")
    prob = _Problem(p, terms, period_m, map_harmonics, train_fraction)
    if prob.train.sum() <= prob.W.shape[1] + 8:
        raise InputError(f"invalid data: {int(prob.train.sum())} decimated samples to fit {prob.W.shape[1]} linear "
                         f"parameters and a model; a longer record is needed")

    # the friction the baseline leaves (u - m a, m from a Coulomb + viscous fit), for the model's scales
    base = np.column_stack([p.a, p.v, np.sign(p.v), np.ones_like(p.v)])
    coef, *_ = np.linalg.lstsq(base, p.u, rcond=None)
    f_est = p.u - coef[0] * p.a - coef[3]
    space = search_space(model, blocks or 1, read_off(p.t, p.x, f_est), p.t, p.x, f_est)
    red = _Reduced(space, model, p, float(p.t[-1] - p.t[0]))
    t, x = drive(p)
    runs = 0

    def frictions(Q, search=True):
        """The decimated friction of each point's model, one parallel batch; None where invalid. The
        elasto-plastic model's blend (RK4) is sub-stepped at SEARCH_RATE_STEP while searching, at the
        default for the result."""
        nonlocal runs
        rate = SEARCH_RATE_STEP if model == "elasto-plastic" and search else None
        sims = run_models(red.model, Q, t, x, rate_step=rate)
        runs += sims.ran
        return [None if F is None else p.decimated(_after_lead(F)) for F in sims]

    def residuals(Q):
        return [np.full(n_train, 1e6) if Fd is None else prob.solve(Fd)[1] for Fd in frictions(Q)]

    def jac(q):
        return fd_jacobian(residuals, q, n_train)[0]

    n_train = int(prob.train.sum())
    best = None
    if red.dim == 0:
        raise InputError(f"invalid model = {model!r}: nothing to search")
    for g in red.guesses:
        sol = least_squares_fit(residuals, g, red.lo, red.hi, n=n_train, max_nfev=max_nfev)
        cost = float(sol.fun @ sol.fun)
        if best is None or cost < best[1]:
            best = (sol.x, cost)
    q = best[0]
    friction = red.model(q)
    Fd = frictions([q], search=False)[0]
    beta, r = prob.solve(Fd)
    lin = dict(zip(prob.names, map(float, beta)))
    W = prob.W[prob.train]
    dof = max(len(r) - len(beta) - red.dim, 1)
    cov = float(r @ r) / dof * np.linalg.pinv(W.T @ W)
    std = dict(zip(prob.names, map(float, np.sqrt(np.maximum(np.diag(cov), 0.0)))))
    model_values, model_std = _model_std(red, q, jac(q), float(r @ r) / dof)
    yhat = Fd + prob.W @ beta
    rel = relerr(prob.y[prob.train], yhat[prob.train])
    held = relerr(prob.y[prob.test], yhat[prob.test]) if prob.test.any() else None
    plant = Plant(mass_kg=lin["mass_kg"], friction=_with_terms(friction, lin, terms, period_m, map_harmonics))
    options = {"cutoff_hz": protocol_options.get("cutoff_hz", 100.0), "drop": protocol_options.get("drop", 49),
               "decimation": p.decimation, "train_fraction": train_fraction}
    return InverseFit(plant=plant, model_name=model, terms=terms, linear=lin, std=std, relerr_percent=rel,
                      relerr_heldout_percent=held, parameters=red.dim + len(beta), evaluations=runs,
                      seconds=time.perf_counter() - start, protocol_options=options, decimated_force=prob.y,
                      decimated_prediction=yhat, train_rows=prob.train, model_values=model_values,
                      model_std=model_std)


def _model_values(m) -> Dict[str, float]:
    """A model's searched parameters by name (a per-element one by element, the curve's as
    ``stribeck.NAME``), its viscous term (fitted linearly) and its choices left out."""
    out: Dict[str, float] = {}
    for p in m.parameters():
        v = getattr(m, p.name)
        if p.name == "viscous_n_s_per_m" or v is None or p.shape == "choice":
            continue
        if p.shape == "per-element":
            out.update({f"{p.name}[{i}]": float(x) for i, x in enumerate(v)})
        elif p.shape == "curve":
            out.update({f"stribeck.{k}": float(x) for k, x in v.to_dict().items()
                        if isinstance(x, (int, float)) and not isinstance(x, bool)})
        else:
            out[p.name] = float(v)
    return out


def _model_std(red, q, J, s2):
    """The model's parameters at the optimum and their standard deviations: the variable-projection
    Jacobian ``J`` (the residual with the linear parameters re-solved, so its covariance
    ``s² (JᵀJ)⁺`` is the nonlinear parameters' own), mapped from the search coordinates to each
    parameter by the delta method (central differences of the coordinates' map)."""
    base = _model_values(red.model(q))
    cov = s2 * np.linalg.pinv(J.T @ J)
    cols = []
    for j in range(red.dim):
        h = 1e-6 * max(1.0, abs(q[j]))
        qp, qm = q.copy(), q.copy()
        qp[j] += h
        qm[j] -= h
        try:
            vp, vm = _model_values(red.model(qp)), _model_values(red.model(qm))
            cols.append([(vp[k] - vm[k]) / (2 * h) for k in base])
        except (ValueError, InputError):
            cols.append([0.0] * len(base))
    G = np.array(cols).T if cols else np.zeros((len(base), 0))
    var = np.einsum("ij,jk,ik->i", G, cov, G) if len(base) else np.zeros(0)
    return base, {k: float(math.sqrt(max(v, 0.0))) for k, v in zip(base, var)}


def _with_terms(friction, lin, terms, period_m, harmonics):
    """The identified model with its linear parameters put back: σ₂ into the model, the rest as Terms."""
    friction = dataclasses.replace(friction, viscous_n_s_per_m=lin.get("viscous_n_s_per_m", 0.0))
    kw = {}
    if "viscous_asymmetry_n_s_per_m" in lin:
        kw["viscous_asymmetry_n_s_per_m"] = lin["viscous_asymmetry_n_s_per_m"]
    if "offset_n" in lin:
        kw["offset_n"] = lin["offset_n"]
    if "position-map" in terms:
        kw["map_period_m"] = period_m
        kw["map_cos_n"] = tuple(lin[f"map_cos_n[{k}]"] for k in range(harmonics))
        kw["map_sin_n"] = tuple(lin[f"map_sin_n[{k}]"] for k in range(harmonics))
    return WithTerms(friction, Terms(**kw)) if kw else friction


@dataclass(frozen=True)
class Prediction:
    """:func:`predict_force`: at the protocol's rows, the predicted force ``u_pred = m ẍ + F`` and the
    friction ``F`` [N]; ``relerr_percent`` against the record's force on the decimated samples (None
    without one)."""

    t: np.ndarray
    u_pred: np.ndarray
    friction_n: np.ndarray
    relerr_percent: Optional[float]


def predict_force(plant: Plant, data: Record, **protocol_options) -> Prediction:
    """The force ``plant`` predicts for ``data``'s motion: its friction driven by the protocol's filtered
    position (:func:`drive_position`) plus ``m ẍ`` (ẍ by the protocol, :func:`frictionlab.identify.protocol.protocol`)."""
    if not isinstance(plant, Plant):
        raise TypeError(f"invalid plant = {plant!r:.60}: expected a frictionlab.Plant")
    p = protocol(data, **protocol_options)
    F = _after_lead(simulate_motion(plant.friction._handle, *drive(p))["friction"])
    u_pred = plant.mass_kg * p.a + F
    rel = None if data.u is None else relerr(p.decimated(p.u), p.decimated(u_pred))
    return Prediction(t=p.t, u_pred=u_pred, friction_n=F, relerr_percent=rel)
