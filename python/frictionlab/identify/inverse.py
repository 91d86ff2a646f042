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
   else), from what the record can show (:mod:`.box`): GMS's slip time constant s(v)/C between one
   sample period and the record's longest memory; every presliding stiffness at most the force scale
   over the record's position resolution; LuGre's σ₁/σ₀ at most the longest memory; every other bound
   is the model class's search space (docs/emps.md). The mass and the viscous level are kept ≥ 0
   (bounded linear least squares);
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

from .._errors import InputError
from ..io.files import plant_to_dict
from ..models.axis import rotary_name, rotary_names
from ..models.friction import MODELS, Plant
from ..models.terms import Terms, WithTerms
from .box import SearchBox, resolution, shortest_reversal
from .maps import FIRST_SMOOTHNESS, inner_folds, choose_smoothness, map_order, roughness_weights, series_table
from .engine import fd_jacobian, least_squares_fit, run_models
from .uncertainty import joint_mass_std as _joint_mass_std, model_std as _model_std, model_values as _model_values
from .metrics import relerr
from .protocol import Protocol, first_kept, protocol
from .prediction import Prediction, predict_force
from .record import Record, is_uniform, resample
from .regressors import (TERM_NAMES, after_lead, check_terms, drive, drive_position,
                         linear_columns, linear_matrix)
from .result import Fit, interval95
from .spaces import coordinate_names, nested_start, read_off, search_space

__all__ = ["TERM_NAMES", "InverseFit", "identify_inverse", "predict_force", "Prediction", "drive_position"]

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
    #: the searched coordinates the optimum left at a bound of the box: (name, "lower" or "upper")
    at_bound: Tuple[Tuple[str, str], ...] = ()
    #: the mass's standard deviation with the model's parameters free too (``std["mass_kg"]`` holds
    #: them fixed); how much wider it is says how much the model trades off against the mass
    mass_std_joint: Optional[float] = None
    #: the searched coordinate the mass trades off against most: the one whose holding narrows the
    #: joint standard deviation most (None without intervals)
    mass_partner: Optional[str] = None
    #: what :func:`predict_force` needs for a 95% prediction band: the linear parameters' names and
    #: covariance, the residual's standard deviation at the full rate, the position map's period
    band: Optional[Dict[str, object]] = field(default=None, repr=False, compare=False)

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
                    "at_bound": [list(b) for b in self.at_bound], "mass_std_joint": self.mass_std_joint,
                    "mass_partner": self.mass_partner,
                    "protocol": self.protocol_options}
        if self.band is not None:
            d["fit"]["prediction_band"] = self.band
        if self.plant.axis != "linear":
            d["fit"] = rotary_names(d["fit"])
            if "prediction_band" in d["fit"]:  # the band names its parameters as values: rotary too
                band = d["fit"]["prediction_band"]
                band["linear"] = [rotary_name(n) for n in band["linear"]]
        return d


class _Problem:
    """The decimated regression of one record: the force, the linear columns, the train/held-out rows."""

    def __init__(self, p: Protocol, terms, period_m, harmonics, train_fraction, rows=None):
        self.p = p
        self.names, cols = linear_columns(p, terms, period_m, harmonics)
        self.W = np.column_stack([p.decimated(c) for c in cols[:MAX_ONE_BY_ONE]]
                                 + ([p.decimated(np.column_stack(cols[MAX_ONE_BY_ONE:]))]
                                    if len(cols) > MAX_ONE_BY_ONE else []))
        self.y = p.decimated(p.u)
        if rows is not None:
            self._take_rows(rows)
        else:
            self.train = (np.ones(len(self.y), dtype=bool) if train_fraction is None
                          else p.train_rows(train_fraction))
            self.test = ~self.train
        lo = np.full(len(self.names), -np.inf)
        for i, name in enumerate(self.names):
            if name in ("mass_kg", "viscous_n_s_per_m"):
                lo[i] = 0.0
        self.lo = lo
        self.ridge, self._qr = None, None

    @classmethod
    def stacked(cls, problems: Sequence["_Problem"], rows=None) -> "_Problem":
        """Several records' problems as one: their decimated rows one after another, the parameters
        shared (every record has the same columns). ``rows``: (train, score) over the stacked rows."""
        if len(problems) == 1 and rows is None:
            return problems[0]
        out = cls.__new__(cls)
        out.p = problems[0].p
        out.names, out.lo = problems[0].names, problems[0].lo
        out.ridge, out._qr = None, None
        out.W = np.vstack([q.W for q in problems])
        out.y = np.concatenate([q.y for q in problems])
        out.train = np.concatenate([q.train for q in problems])
        out.test = np.concatenate([q.test for q in problems])
        if rows is not None:
            out._take_rows(rows)
        return out

    def _take_rows(self, rows) -> None:
        """``rows = (train, score)``: two boolean masks over the decimated samples, checked."""
        self.train, self.test = (np.asarray(r, dtype=bool) for r in rows)
        self._qr = None
        for name, r in (("train", self.train), ("score", self.test)):
            if r.shape != self.y.shape:
                raise InputError(f"invalid rows: the {name} mask has {r.shape[0]} entries, the data "
                                 f"{len(self.y)} decimated samples")

    def solve(self, Fd):
        """The linear parameters for the friction ``Fd`` (decimated): (beta, residual on the train rows).
        With a ridge (the map's smoothness, :mod:`.maps`) the penalised least squares, by one QR of the
        training rows stacked on the penalty's, kept for every friction the search tries."""
        from scipy.optimize import lsq_linear

        y = self.y - Fd
        W, r = self.W[self.train], y[self.train]
        if self.ridge is None:
            beta, *_ = np.linalg.lstsq(W, r, rcond=None)
            if np.any(beta < self.lo):
                beta = lsq_linear(W, r, bounds=(self.lo, np.full_like(self.lo, np.inf))).x
            return beta, r - W @ beta
        if self._qr is None:
            self._qr = np.linalg.qr(np.vstack([W, np.diag(np.sqrt(self.ridge))[self.ridge > 0]]))
        q, R = self._qr
        from scipy.linalg import solve_triangular

        beta = solve_triangular(R, q[:len(r)].T @ r)
        if np.any(beta < self.lo):
            A = np.vstack([W, np.diag(np.sqrt(self.ridge))[self.ridge > 0]])
            rr = np.concatenate([r, np.zeros(int((self.ridge > 0).sum()))])
            beta = lsq_linear(A, rr, bounds=(self.lo, np.full_like(self.lo, np.inf))).x
        return beta, r - W @ beta

    def residual(self, Fd) -> np.ndarray:
        """What the search minimises the squares of: the training rows' residual, and with a ridge the
        penalty's rows ``√w β`` (so the search's optimum is the penalised one)."""
        beta, r = self.solve(Fd)
        if self.ridge is None:
            return r
        return np.concatenate([r, np.sqrt(self.ridge[self.ridge > 0]) * beta[self.ridge > 0]])

    def set_smoothness(self, smoothness: float) -> None:
        """The map's ridge at ``smoothness`` (:func:`.maps.roughness_weights`; 0: none)."""
        self.ridge = roughness_weights(self.names, self.W[self.train], smoothness)
        self._qr = None

    @property
    def n_residual(self) -> int:
        return int(self.train.sum()) + (0 if self.ridge is None else int((self.ridge > 0).sum()))


#: The linear columns decimated one by one (as always); a long map's beyond them, as one array.
MAX_ONE_BY_ONE = 24
#: The folds inside the training rows that choose a map's smoothness.
DEFAULT_MAP_FOLDS = 5

#: The elasto-plastic blend's sub-step (its rate times the step) while an identification searches: 0.5
#: rather than the default 0.05 cuts a run on EMPS from 2.7 s to 0.1 s; its force differs by far less
#: than the fit's residual, and the result is evaluated at the default.
SEARCH_RATE_STEP = 0.5


def identify_inverse(data, *, model: str = "static", blocks: Optional[int] = None,
                     terms: Sequence[str] = ("viscous", "offset"), train_fraction: Optional[float] = None,
                     map_period_m: Optional[float] = None, map_harmonics: Optional[int] = None,
                     map_points: Optional[int] = None, map_smoothness=None, max_speed: Optional[float] = None,
                     map_max_speed: Optional[float] = None, max_nfev: int = 30, rows=None,
                     starts: Sequence[object] = (), uncertainty: bool = True,
                     bounds: Optional[Dict[str, Tuple[float, float]]] = None, guesses: Optional[int] = None,
                     hold: Optional[Dict[str, object]] = None, **protocol_options) -> InverseFit:
    """Identify ``model`` (a model registry's name; ``blocks`` elements for GMS and Maxwell-slip) and
    the mass from ``data``'s ``t,x,u`` by its inverse dynamics (the module docs). ``data``: a
    :class:`Record`, or a list of them (several records of one machine: the parameters shared, each
    record's model started at rest at its first sample, its own protocol, so the records may differ in
    sampling period; their decimated rows are scored together). A record whose clock is not uniform
    (steps varying by more than :data:`~.record.SAMPLING_TOLERANCE`) is resampled to its mean step
    first (:func:`.record.resample`; the fit record states the interpolation error). ``terms``: which of
    :data:`TERM_NAMES` the fit uses. ``train_fraction``: fit on the decimated samples with
    ``t < t₀ + train_fraction (t_end − t₀)`` and score the rest (held out); or ``rows = (train,
    score)``, two boolean masks over the decimated samples (a fold of :mod:`.validate`), the held-out
    error then the score rows'. ``starts``: friction models of the same kind with one element fewer
    (GMS, Maxwell-slip) whose optimum the search also starts from, split into this element count
    (:func:`.spaces.nested_start`: the same model exactly, so the fit is never worse than theirs).
    ``uncertainty=False``: no intervals of the model's parameters (a fold's fit, where only its error
    counts: it saves the Jacobians' runs). A searched coordinate the optimum leaves at a bound of its
    box is held there (``at_bound``): it is not counted in ``parameters`` nor in the intervals.
    ``bounds``: ``{parameter: (low, high)}`` overriding the box of a positive parameter the search
    takes the logarithm of (``c_n_per_s``, ``stribeck.stribeck_velocity_m_per_s``,
    ``stiffness_n_per_m[0]``, ...: :func:`.spaces.physical_name`). ``guesses``: how many of the model
    class's starting points the search uses (default: all; the starting set of a stability check).
    ``map_harmonics``: the position map's order (default 3; with ``map_points``, the order the record
    resolves, at most K/2); an order beyond what the record resolves is an error naming the limit
    (:func:`.maps.resolvable_order`). ``map_points``: the identified map as a periodic table of K points
    (the series at its points, :mod:`.maps`). ``map_smoothness``: the map's roughness penalty, a
    dimensionless weight ≥ 0, or ``"folds"`` (chosen by cross-validation inside the training rows); by
    default none for a series of at most 8 harmonics (the fit as before the penalty existed), ``"folds"``
    for a longer one or a table. ``max_speed``: fit on the decimated rows moving slower than this alone
    (the held-out rows are scored as they are): where the drive's force at speed is not what the model
    sees (an ODrive's measured current falls below the command at speed, and its map fitted over every
    row came out 1.5x too small, benchmarks/odrive_cogging.py). ``map_max_speed``: the map alone from
    those rows: a first fit with ``max_speed`` gives the map, then everything else is fitted on every
    training row with the map held at it (the fit record's ``map.first_stage``; the prediction band
    leaves the map's own uncertainty out). ``hold``: ``{parameter: value}`` over the names ``bounds``
    takes, each held at a number or at the ``"floor"`` or ``"ceiling"`` of its box instead of searched
    (not counted in ``parameters``; the fit record lists them, ``protocol.held``): how a flagged model is
    reduced
    (:func:`.validate.reduction`). ``protocol_options``:
    :func:`frictionlab.identify.protocol.protocol`'s (``cutoff_hz``, ``drop``, ``decimation``)."""
    args = dict(locals())
    start = time.perf_counter()
    if map_max_speed is not None:
        return _map_from_slow_rows(args, start)
    fixed_map = protocol_options.pop("_fixed_map", None)
    if model not in MODELS:
        raise InputError(f"invalid model = {model!r}: expected one of {', '.join(MODELS)}")
    cls = MODELS[model]
    if cls.ELEMENTS:
        if blocks is None or int(blocks) < 1:
            raise InputError(f"invalid blocks = {blocks!r}: the {model} model needs its number of elements (>= 1)")
        blocks = int(blocks)
    terms = check_terms(terms)
    records = [data] if isinstance(data, Record) else list(data)
    if not records or not all(isinstance(r, Record) for r in records):
        raise InputError(f"invalid data: expected a Record or a list of Records, got {type(data).__name__}")
    axes = {r.axis for r in records}
    if len(axes) > 1:
        raise InputError(f"invalid data: records of different axes in one fit ({', '.join(sorted(axes))})")
    for i, r in enumerate(records):
        if r.u is None:
            raise InputError(f"invalid data: record {i} has no force u to identify from")
    res = resolution(records)  # of the positions as recorded, before any resampling
    resampled = []
    for i, r in enumerate(records):
        if not is_uniform(r.t):
            records[i], err = resample(r)
            resampled.append({"record": i, **err})
    if train_fraction is not None and rows is not None:
        raise InputError("invalid train_fraction and rows: give one of them")
    if train_fraction is not None and not (0.0 < train_fraction < 1.0):
        raise InputError(f"invalid train_fraction = {train_fraction!r}: it must be in (0, 1)")
    protos = [protocol(r, **protocol_options) for r in records]
    p = max(protos, key=lambda q: len(q.t))  # the longest record sets the scales of the search
    period_m = (float(max(np.ptp(q.x) for q in protos)) if map_period_m is None else float(map_period_m))
    if not (math.isfinite(period_m) and period_m > 0):
        raise InputError(f"invalid map_period_m = {map_period_m!r}: it must be > 0 and finite")
    map_harmonics, map_smoothness, map_info = map_order(protos, terms, period_m, map_harmonics, map_points,
                                                         map_smoothness, protocol_options.get("cutoff_hz", 100.0))
    if len(protos) == 1:
        prob = _Problem(p, terms, period_m, map_harmonics, train_fraction, rows)
    else:
        prob = _Problem.stacked([_Problem(q, terms, period_m, map_harmonics, train_fraction) for q in protos], rows)
    if "position-map" in terms:
        vd = np.concatenate([q.decimated(q.v) for q in protos])[prob.train]
        scale_v = float(np.max(np.abs(vd))) if len(vd) else 0.0
        if scale_v > 0 and (np.all(vd > -1e-3 * scale_v) or np.all(vd < 1e-3 * scale_v)):
            import warnings

            warnings.warn("the record moves one way only: its position map is fitted with the direction's "
                          "friction level folded in (the map's zero mean and the level, and a level that depends "
                          "on the direction, cannot be told apart without motion both ways)", stacklevel=2)
            map_info["one_way"] = True
    y_fixed = np.zeros_like(prob.y)
    if fixed_map is not None:  # the map held (map_max_speed's second stage): its force off the target
        idx = [i for i, n in enumerate(prob.names) if n in fixed_map]
        y_fixed = prob.W[:, idx] @ np.array([fixed_map[prob.names[i]] for i in idx])
        keep = [i for i in range(len(prob.names)) if i not in idx]
        prob.y, prob.W = prob.y - y_fixed, prob.W[:, keep]
        prob.names, prob.lo = [prob.names[i] for i in keep], prob.lo[keep]
    if max_speed is not None:
        if isinstance(max_speed, bool) or not isinstance(max_speed, (int, float)) or not (
                math.isfinite(max_speed) and max_speed > 0):
            raise InputError(f"invalid max_speed = {max_speed!r}: it must be a finite number > 0")
        slow = np.concatenate([np.abs(q.decimated(q.v)) < max_speed for q in protos])
        prob.train = prob.train & slow
        prob._qr = None
    if prob.train.sum() <= prob.W.shape[1] + 8:
        raise InputError(f"invalid data: {int(prob.train.sum())} decimated samples to fit {prob.W.shape[1]} linear "
                         f"parameters and a model; a longer record is needed"
                         + (f" (or a max_speed above {max_speed!r}, which leaves these)" if max_speed else ""))

    # the friction the baseline leaves (u - m a, m from a Coulomb + viscous fit), for the model's scales
    base = np.column_stack([p.a, p.v, np.sign(p.v), np.ones_like(p.v)])
    coef, *_ = np.linalg.lstsq(base, p.u, rcond=None)
    f_est = p.u - coef[0] * p.a - coef[3]
    scales = read_off(p.t, p.x, f_est)
    space = search_space(model, blocks or 1, scales, p.t, p.x, f_est)
    red = SearchBox(space, model, min(protos, key=lambda q: q.period_s), float(p.t[-1] - p.t[0]),
                    reversal_s=shortest_reversal(protos), bounds=bounds, elements=blocks or 1, hold=hold,
                    resolution_m=res, force_n=scales["force_n"])
    if guesses is not None:
        if not (isinstance(guesses, int) and guesses >= 1):
            raise InputError(f"invalid guesses = {guesses!r}: a whole number >= 1")
        red.guesses = red.guesses[:guesses]
    for smaller in starts:
        red.guesses.append(np.clip(nested_start(space, smaller)[red.free], red.lo, red.hi))
    drives = [drive(q) for q in protos]
    runs = 0

    def frictions(Q, search=True):
        """The decimated friction of each point's model over every record (one parallel batch a
        record), None where invalid. The elasto-plastic model's blend (RK4) is sub-stepped at
        SEARCH_RATE_STEP while searching, at the default for the result."""
        nonlocal runs
        rate = SEARCH_RATE_STEP if model == "elasto-plastic" and search else None
        per = []
        for q, (t, x) in zip(protos, drives):
            sims = run_models(red.model, Q, t, x, rate_step=rate)
            runs += sims.ran
            per.append([None if F is None else q.decimated(after_lead(F)) for F in sims])
        if len(per) == 1:
            return per[0]
        return [None if any(c[j] is None for c in per) else np.concatenate([c[j] for c in per])
                for j in range(len(Q))]

    def residuals(Q):
        return [np.full(prob.n_residual, 1e6) if Fd is None else prob.residual(Fd) for Fd in frictions(Q)]

    def jac(q):
        return fd_jacobian(residuals, q, prob.n_residual)[0]

    def searched(guesses):
        best = None
        for g in guesses:
            sol = least_squares_fit(residuals, g, red.lo, red.hi, n=prob.n_residual, max_nfev=max_nfev)
            cost = float(sol.fun @ sol.fun)
            if best is None or cost < best[1]:
                best = (sol.x, cost)
        return best[0]

    if red.dim == 0:
        raise InputError(f"invalid model = {model!r}: nothing to search")
    if map_smoothness == "folds":
        prob.set_smoothness(FIRST_SMOOTHNESS)
        q = searched(red.guesses)
        sizes = [len(q_.decimated_times()) for q_ in protos]
        masks = inner_folds(sizes, prob.train, protos, DEFAULT_MAP_FOLDS, protocol_options.get("cutoff_hz", 100.0))
        choice = choose_smoothness(prob.W, prob.y, frictions([q], search=False)[0], prob.names, masks)
        map_info["smoothness_folds"] = choice
        prob.set_smoothness(choice["smoothness"])
        q = searched([q])
    else:
        prob.set_smoothness(float(map_smoothness or 0.0))
        q = searched(red.guesses)
    friction = red.model(q)
    Fd = frictions([q], search=False)[0]
    beta, r = prob.solve(Fd)
    lin = dict(zip(prob.names, map(float, beta)))
    lin_all = {**lin, **(fixed_map or {})}
    W = prob.W[prob.train]
    # a coordinate the optimum left at a bound of its box is held there: not a free parameter
    span = red.hi - red.lo
    names = coordinate_names(model, blocks or 1)
    free_names = [names[i] if i < len(names) else f"q[{i}]" for i in red.free]
    sides = [("lower" if q[j] <= red.lo[j] + 1e-6 * span[j] else "upper" if q[j] >= red.hi[j] - 1e-6 * span[j]
              else None) for j in range(red.dim)]
    at_bound = tuple((free_names[j], side) for j, side in enumerate(sides) if side)
    active = [j for j, side in enumerate(sides) if not side]
    G = W.T @ W
    if prob.ridge is None:
        lin_dof, cov_unit = float(len(beta)), np.linalg.pinv(G)
    else:  # the penalised estimator: its effective parameters and its sandwich covariance
        inv = np.linalg.pinv(G + np.diag(prob.ridge))
        hat = np.diag(inv @ G)
        lin_dof, cov_unit = float(hat.sum()), inv @ G @ inv
        map_info["effective_parameters"] = float(hat[prob.ridge > 0].sum())
    dof = max(len(r) - lin_dof - len(active), 1)
    cov = float(r @ r) / dof * cov_unit
    std = dict(zip(prob.names, map(float, np.sqrt(np.maximum(np.diag(cov), 0.0)))))
    model_values, model_std, mass_joint, partner = _model_values(friction), {}, None, None
    if uncertainty:
        model_values, model_std = _model_std(red, q, jac(q), float(r @ r) / dof, active)
        mass_joint, k = _joint_mass_std(lambda Q: [None if F is None else F[prob.train] for F in frictions(Q)], q,
                                        active, W, prob.names.index("mass_kg"), float(r @ r) / dof)
        partner = None if k is None else free_names[active[k]]
    yhat = Fd + prob.W @ beta
    band = None
    if uncertainty:
        # the residual at the full rate, over the training rows (each full-rate sample belongs to the
        # decimated row nearest it), for a prediction band of the measured force
        rf, offset = [], 0
        for pq, (t, x) in zip(protos, drives):
            full = run_models(red.model, [q], t, x)[0]
            names_all = linear_columns(pq, terms, period_m, map_harmonics)[0]
            u_hat = after_lead(full) + linear_matrix(pq, terms, period_m, map_harmonics) @ np.array(
                [lin_all[n] for n in names_all])
            nd = len(pq.decimated_times())
            k = np.clip(np.rint((np.arange(len(pq.t)) - first_kept(len(pq.t), pq.decimation)) / pq.decimation)
                        .astype(int), 0, nd - 1)
            rf.append((pq.u - u_hat)[prob.train[offset:offset + nd][k]])
            offset += nd
        rf = np.concatenate(rf)
        band = {"linear": list(prob.names), "covariance": cov.tolist(), "map_period_m": period_m,
                "residual_std_n": float(np.sqrt(np.mean(rf ** 2))),
                "method": "the linear parameters' covariance (delta method, the model's parameters held at "
                          "their fit) plus the full-rate residual's variance"}
    y_all, yhat = prob.y + y_fixed, yhat + y_fixed
    rel = relerr(y_all[prob.train], yhat[prob.train])
    held = relerr(y_all[prob.test], yhat[prob.test]) if prob.test.any() else None
    lin = lin_all
    plant = Plant(mass_kg=lin["mass_kg"],
                  friction=_with_terms(friction, lin, terms, period_m, map_harmonics, map_points), axis=records[0].axis)
    options = {"cutoff_hz": protocol_options.get("cutoff_hz", 100.0), "drop": protocol_options.get("drop", 49),
               "decimation": p.decimation, "train_fraction": train_fraction}
    if len(records) > 1:
        options["records"] = len(records)
    if resampled:
        options["resampled"] = resampled
    if red.held:
        options["held"] = dict(red.held)
    if records[0].axis != "linear":
        options["axis"] = records[0].axis
    if map_info:
        options["map"] = map_info
    if max_speed is not None:
        options["max_speed"] = float(max_speed)
        options["rows_fitted"] = int(prob.train.sum())
    return InverseFit(plant=plant, model_name=model, terms=terms, linear=lin, std=std, relerr_percent=rel,
                      relerr_heldout_percent=held, parameters=len(active) + int(round(lin_dof)), evaluations=runs,
                      seconds=time.perf_counter() - start, protocol_options=options, decimated_force=y_all,
                      decimated_prediction=yhat, train_rows=prob.train, model_values=model_values,
                      model_std=model_std, at_bound=at_bound, mass_std_joint=mass_joint, mass_partner=partner,
                      band=band)


def _map_from_slow_rows(args: dict, start: float) -> InverseFit:
    """``identify_inverse`` with ``map_max_speed`` (its docs): the map from the slow rows, then the rest
    on every row with the map held."""
    a = {k: v for k, v in args.items() if k not in ("data", "protocol_options", "map_max_speed")}
    po = dict(args["protocol_options"])
    if a["max_speed"] is not None:
        raise InputError("invalid max_speed and map_max_speed: give one of them")
    if "position-map" not in check_terms(a["terms"]):
        raise InputError(f"invalid map_max_speed = {args['map_max_speed']!r}: the fit has no position map "
                         f"(add the position-map term)")
    first = identify_inverse(args["data"], **{**a, "max_speed": args["map_max_speed"], "uncertainty": False}, **po)
    info = first.protocol_options["map"]
    fixed = {n: v for n, v in first.linear.items() if n.startswith("map_")}
    second = identify_inverse(args["data"], **{**a, "map_harmonics": info["harmonics"], "map_smoothness": 0.0},
                              _fixed_map=fixed, **po)
    options = dict(second.protocol_options)
    options["map"] = {**options.get("map", {}), "first_stage": {
        "max_speed": float(args["map_max_speed"]), "rows_fitted": first.protocol_options["rows_fitted"],
        "relerr_percent": first.relerr_percent, **{k: v for k, v in info.items() if k != "period_m"}}}
    # the map's standard deviations are the first stage's (conditional on its model, as every one is)
    std = {**second.std, **{n: first.std[n] for n in fixed}}
    n_map = info.get("effective_parameters", len(fixed))
    return dataclasses.replace(second, protocol_options=options, seconds=time.perf_counter() - start,
                               evaluations=first.evaluations + second.evaluations, std=std,
                               parameters=second.parameters + int(round(n_map)))


def _with_terms(friction, lin, terms, period_m, harmonics, points=None):
    """The identified model with its linear parameters put back: σ₂ into the model, the rest as Terms."""
    friction = dataclasses.replace(friction, viscous_n_s_per_m=lin.get("viscous_n_s_per_m", 0.0))
    kw = {}
    if "viscous_asymmetry_n_s_per_m" in lin:
        kw["viscous_asymmetry_n_s_per_m"] = lin["viscous_asymmetry_n_s_per_m"]
    if "offset_n" in lin:
        kw["offset_n"] = lin["offset_n"]
    if "position-map" in terms:
        kw["map_period_m"] = period_m
        cos = tuple(lin[f"map_cos_n[{k}]"] for k in range(harmonics))
        sin = tuple(lin[f"map_sin_n[{k}]"] for k in range(harmonics))
        if points is None:
            kw["map_cos_n"], kw["map_sin_n"] = cos, sin
        else:
            kw["map_table_n"] = tuple(float(v) for v in series_table(cos, sin, points))
    return WithTerms(friction, Terms(**kw)) if kw else friction


