"""A servo identified from its own logs: the motor's constants and the friction fitted to the replay (each
log simulated from its first state under its goal positions, the firmware's loop closed on the simulated
angle, BAM's score: the mean absolute angle error).

**The search** is least squares on the replay (``scipy.optimize.least_squares``, trust-region reflective
within the parameters' bounds, a finite-difference Jacobian: each replay is a few tenths of a millisecond
in the core), with a soft-L1 loss whose scale (``LOSS_SCALE_RAD``, 3 mrad: two steps of a 4096-count encoder) makes it the
absolute error beyond the encoder's resolution, so that the fit minimises what it is scored by (a scale of
10 or 30 mrad, closer to least squares, fitted the XL330's logs worse: ``docs/actuators.md``); no parameter enters a closed-loop
replay linearly, so there is nothing to project out. **Continuation, not luck**: BAM's models are nested
(M1 ⊂ M3 ⊂ M4 ⊂ M5 ⊂ M6, M1 ⊂ M2 ⊂ M4), so each is started from the fits of the models it contains (its extra
terms at zero, where it equals them; its training error can then only improve on theirs) and from its box's
centre and quasi-random points (``starts`` in all), and the lowest training cost wins. **The model** is chosen by
cross-validation inside the training logs (``model = "auto"``): each of the candidate models fitted with one
trajectory's logs (that motion at every gain) left out at a time (``folds = "trajectory"``, the default) or one
gain's (``"gain"``), scored on them, the least mean held-out error chosen and refitted on all the training
logs; a log held out by the caller (``validation_kp``) is never seen. Why trajectories by default: with one
gain of BAM's four held out, a gain fold fits on two gains and extrapolates to the third, and on the XL330's
logs those scores chose M1 with kp = 400 held out (0.0727 against 0.0742–0.0768 rad), where trajectory
folds (nine logs to fit each) separate it from M3 (0.0720 against 0.0429): ``docs/actuators.md``.
The tolerances (``FTOL``) are loose (1e-5): tightened to 1e-8, M1–M4 fitted with kp = 100 held out
moved their training error by 1e-4 rad or less and took up to three times as long.

Parameterisation: the motor's ``kt`` and ``resistance`` enter the replay as ``kt/R`` (torque per volt) and
``kt²/R`` (the back-EMF's damping) but for the current limit; the search runs on the logarithms of the
positive scales (``kt``, ``resistance``, ``armature``, ``stribeck_speed``) within BAM's bounds for the family.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import _core
from .._errors import InputError, SimulationError
from .logs import ServoLog, hold_out_kp
from .servo import PARAMETER_NAMES, ServoParams, motor, replay

__all__ = ["MODELS", "BUDGET_MODELS", "DYNAMIC", "ServoFit", "fit_servo", "identify_servo", "score", "LOSS_SCALE_RAD"]

#: The soft-L1 loss's scale [rad]: two counts of a 4096-count encoder (the module docs).
LOSS_SCALE_RAD = 0.003
#: least_squares' relative tolerances on the cost and the step
FTOL = 1e-5

#: The models the identification knows: the parameters each frees (beside the motor's four). ``load``
#: ties k_m = k_e (BAM's M3/M4, one coefficient on |τ_e − τ_m|), ``load_stribeck`` the same under the
#: Stribeck factor.
MODELS: Dict[str, Tuple[str, ...]] = {
    "m1": ("coulomb", "viscous"),
    "m2": ("coulomb", "viscous", "stribeck", "stribeck_speed", "stribeck_exponent"),
    "m3": ("coulomb", "viscous", "load"),
    "m4": ("coulomb", "viscous", "stribeck", "stribeck_speed", "stribeck_exponent", "load", "load_stribeck"),
    "m5": ("coulomb", "viscous", "stribeck", "stribeck_speed", "stribeck_exponent", "load_motor",
           "load_external", "load_motor_stribeck", "load_external_stribeck"),
    "m6": ("coulomb", "viscous", "stribeck", "stribeck_speed", "stribeck_exponent", "load_motor",
           "load_external", "load_motor_stribeck", "load_external_stribeck", "quad_motor", "quad_external"),
}
#: BAM's M4 with its Coulomb, Stribeck and viscous levels in a LuGre model beside the budget (which keeps
#: the load-dependent levels): the bristles' stiffness σ₀ and damping σ₁ free besides (presliding, the
#: frictional lag: ``docs/actuators.md``, "A dynamic model beside the budget"). Not among the default
#: candidates of ``auto``: its replays take several substeps (the explicit coupling's) and cost more.
DYNAMIC = {"m4-lugre": "lugre"}
MODELS["m4-lugre"] = MODELS["m4"] + ("sigma0", "sigma1")
#: The budget models ``auto`` chooses among by default.
BUDGET_MODELS = ("m1", "m2", "m3", "m4", "m5", "m6")
#: Which models each is started from (it contains them; a stiff LuGre beside the budget is M4's law).
_CONTAINS = {"m1": (), "m2": ("m1",), "m3": ("m1",), "m4": ("m2", "m3"), "m5": ("m4",), "m6": ("m5",),
             "m4-lugre": ("m4",)}
_MOTOR_FREE = ("kt", "resistance", "armature", "q_offset")
# BAM's bounds (bam/model.py, its XL330's max_load_friction 0.5)
_BOUNDS = {"q_offset": (-0.1, 0.1), "coulomb": (0.0, 0.2), "stribeck": (0.0, 0.2), "stribeck_speed": (0.01, 5.0),
           "stribeck_exponent": (0.5, 10.0), "viscous": (0.0, 1.0), "load": (0.0, 0.5), "load_stribeck": (0.0, 1.0),
           "load_motor": (0.0, 0.5), "load_external": (0.0, 0.5), "load_motor_stribeck": (0.0, 1.0),
           "load_external_stribeck": (0.0, 1.0), "quad_motor": (0.0, 0.01), "quad_external": (0.0, 0.01),
           # the LuGre's bristles at the output: a presliding range of 0.05 to 50 mrad at 0.05 N·m
           "sigma0": (1.0, 1000.0), "sigma1": (1e-5, 0.1)}
_LOG_SCALED = {"kt", "resistance", "armature", "stribeck_speed", "sigma0", "sigma1"}
#: The values a dynamic model's fit starts its own parameters at (stiff, little damping: the budget's law)
_DYNAMIC_START = {"sigma0": 1000.0, "sigma1": 1e-3}
_TIED = {"load": ("load_motor", "load_external"), "load_stribeck": ("load_motor_stribeck", "load_external_stribeck")}


def _free(model: str) -> Tuple[str, ...]:
    if model not in MODELS:
        raise InputError(f"invalid model = {model!r}: expected auto or one of {', '.join(MODELS)}")
    return _MOTOR_FREE + MODELS[model]


class _Box:
    """The free parameters of a model as a point of [0, 1]^n (log scale for the positive scales)."""

    def __init__(self, motor_name: str, names: Sequence[str]):
        bounds = {**_BOUNDS, **motor(motor_name).bounds}
        self.names = tuple(names)
        self.lo = np.array([bounds[n][0] for n in names], dtype=float)
        self.hi = np.array([bounds[n][1] for n in names], dtype=float)
        self.log = np.array([n in _LOG_SCALED for n in names])

    def values(self, z: np.ndarray) -> Dict[str, float]:
        x = self.lo + z * (self.hi - self.lo)
        lg = self.log
        x[lg] = np.exp(np.log(self.lo[lg]) + z[lg] * (np.log(self.hi[lg]) - np.log(self.lo[lg])))
        out: Dict[str, float] = {}
        for n, v in zip(self.names, x):
            for k in _TIED.get(n, (n,)):
                out[k] = float(v)
        return out

    def point(self, values: Dict[str, float]) -> np.ndarray:
        values = {**_DYNAMIC_START, **values}
        x = np.array([values[_TIED[n][0]] if n in _TIED else values[n] for n in self.names], dtype=float)
        x = np.clip(x, self.lo, self.hi)
        z = (x - self.lo) / (self.hi - self.lo)
        lg = self.log
        z[lg] = (np.log(x[lg]) - np.log(self.lo[lg])) / (np.log(self.hi[lg]) - np.log(self.lo[lg]))
        return np.clip(z, 0.0, 1.0)


@dataclass(frozen=True)
class ServoFit:
    """A fitted servo: its parameters, its mean training error, and what the search spent."""

    params: ServoParams
    train_mae: float
    evaluations: int
    seconds: float
    held_out: Dict[str, float] = field(default_factory=dict)


def _as_replayed(base: ServoParams, model: str, values: Dict[str, float]) -> ServoParams:
    """The servo a fit's ``values`` describe: for a dynamic model, its levels moved from the budget into the
    registry model beside it (the module docs, :data:`DYNAMIC`)."""
    servo = {k: v for k, v in values.items() if k in PARAMETER_NAMES}
    if model not in DYNAMIC:
        return base.with_values(servo, model=model)
    from ..models import ExponentialStribeck, LuGre

    curve = ExponentialStribeck(coulomb_n=max(servo["coulomb"], 1e-9),
                                static_n=max(servo["coulomb"], 1e-9) + servo["stribeck"],
                                stribeck_velocity_m_per_s=servo["stribeck_speed"], shape=servo["stribeck_exponent"])
    lugre = LuGre(sigma0_n_per_m=values["sigma0"], sigma1_n_s_per_m=values["sigma1"],
                  viscous_n_s_per_m=servo["viscous"], stribeck=curve)
    return base.with_values({**servo, "coulomb": 0.0, "stribeck": 0.0, "viscous": 0.0}, model=model, friction=lugre)


def _coupled_substeps(base: ServoParams, logs: Sequence[ServoLog], model: str) -> int:
    """The substeps a dynamic model's replays need across its whole box: the explicit coupling's bound
    ``k h² + 2 c h ≤ 2 J`` (the sim crate's ``longest_coupled_step``) at the stiffest bristles, the most
    damping and the lightest bench."""
    if model not in DYNAMIC:
        return base.substeps
    bounds = {**_BOUNDS, **motor(base.motor).bounds}
    k, c = bounds["sigma0"][1], bounds["sigma1"][1] + bounds["viscous"][1]
    j = bounds["armature"][0] + min((g.mass_kg * g.length_m ** 2 for g in logs), default=0.0)
    h = _core.servo_coupled_step(k, c, j)
    dt = max(float(np.max(np.diff(g.t))) for g in logs)
    return max(base.substeps, int(np.ceil(dt / h * 1.0001)))


def score(params: ServoParams, logs: Sequence[ServoLog]) -> float:
    """BAM's score over ``logs``: the mean over logs of each replay's mean absolute angle error [rad]."""
    return float(np.mean([replay(params, g).mae for g in logs]))


def _fit_one(base: ServoParams, logs: Sequence[ServoLog], model: str, starts: List[Dict[str, float]],
             max_evaluations: int) -> Tuple[ServoParams, float, int]:
    from scipy.optimize import least_squares

    box = _Box(base.motor, _free(model))
    # each log weighs the same (BAM's score is a mean over logs of each log's mean); the loss's scale in
    # the weighted residuals' units (one scale for all: the logs' lengths differ by a sample or so)
    weights = [1.0 / np.sqrt(g.t.size * len(logs)) for g in logs]
    total = sum(g.t.size for g in logs)
    scale = LOSS_SCALE_RAD * float(np.mean(weights))

    base = base.with_values({}, substeps=_coupled_substeps(base, logs, model))

    def residual(z):
        values = dict(base.values)
        values.update(box.values(z))
        try:
            if model in DYNAMIC:
                p, vec = _as_replayed(base, model, values), None
            else:
                p, vec = base, np.array([values[k] for k in PARAMETER_NAMES])
            return np.concatenate([replay(p, g, vector=vec).error * w for g, w in zip(logs, weights)])
        except SimulationError:
            return np.full(total, 10.0 * scale)

    best, evaluations = None, 0
    for start in starts:
        r = least_squares(residual, box.point(start), bounds=(0.0, 1.0), loss="soft_l1", f_scale=scale,
                          diff_step=1e-3, max_nfev=max_evaluations, ftol=FTOL, xtol=FTOL)
        evaluations += r.nfev + (r.njev or 0) * len(box.names)
        if best is None or r.cost < best.cost:
            best = r
    values = dict(base.values)
    values.update(box.values(best.x))
    params = _as_replayed(base, model, values)
    return params, score(params, logs), evaluations


def fit_servo(logs: Sequence[ServoLog], motor_name: str, model: str, *, supply: str = "entries",
              integration: str = "semi-implicit", substeps: int = 1, starts: int = 4,
              max_evaluations: int = 300, _chain: Optional[Dict[str, ServoParams]] = None) -> ServoFit:
    """``model`` (one of :data:`MODELS`) fitted to ``logs`` (the module docs): started from the fits of
    the models it contains (fitted here first, or taken from ``_chain``) and ``starts`` quasi-random
    points."""
    from scipy.stats import qmc

    t0 = time.perf_counter()
    _free(model)
    if not logs:
        raise InputError("invalid logs: no log to fit")
    fam = motor(motor_name)
    for g in logs:
        if g.motor.lower() != fam.name:
            raise InputError(f"invalid log {g.path}: its motor is {g.motor!r}, not {fam.name!r}")
    chain = {} if _chain is None else _chain
    base = ServoParams(fam.name, {"kt": float(np.sqrt(np.prod(fam.bounds["kt"]))),
                                  "resistance": float(np.sqrt(np.prod(fam.bounds["resistance"])))},
                       supply=supply, integration=integration, substeps=substeps)
    evaluations = 0
    begin: List[Dict[str, float]] = []
    for inner in _CONTAINS[model]:
        if inner not in chain:
            f = fit_servo(logs, fam.name, inner, supply=supply, integration=integration, substeps=substeps,
                          starts=starts, max_evaluations=max_evaluations, _chain=chain)
            evaluations += f.evaluations
        begin.append(dict(chain[inner].values))
    box = _Box(fam.name, _free(model))
    # the box's centre, then scrambled Halton points inside its central 80 %
    z = np.vstack([np.full(len(box.names), 0.5), qmc.Halton(len(box.names), seed=7).random(starts - 1) * 0.8 + 0.1])
    begin += [{**base.values, **box.values(p)} for p in z]
    params, mae, n = _fit_one(base, logs, model, begin, max_evaluations)
    evaluations += n
    chain[model] = params
    return ServoFit(params, mae, evaluations, time.perf_counter() - t0)


def _folds(logs: Sequence[ServoLog], by: str):
    """The cross-validation's (training, held-out) pairs: one gain left out at a time (``"gain"``), or one
    trajectory (``"trajectory"``: the logs of one motion at every gain)."""
    if by not in ("gain", "trajectory"):
        raise InputError(f"invalid folds = {by!r}: expected gain or trajectory")
    key = (lambda g: g.kp) if by == "gain" else (lambda g: g.trajectory)
    groups = sorted({key(g) for g in logs})
    if len(groups) < 2:
        raise InputError(f"invalid model = auto: choosing by cross-validation over folds = {by} needs logs of two "
                         f"{'gains' if by == 'gain' else 'trajectories'} or more (these have "
                         f"{', '.join(map(str, groups))}); name a model")
    return [([g for g in logs if key(g) != k], [g for g in logs if key(g) == k]) for k in groups]


#: The replay's options ``auto`` chooses among (``supply``, ``integration``).
SUPPLIES = ("entries", "log")
INTEGRATIONS = ("semi-implicit", "bam")


def identify_servo(logs: Sequence[ServoLog], motor_name: str, model: str = "auto", *,
                   validation_kp: Optional[float] = None, candidates: Sequence[str] = BUDGET_MODELS,
                   folds: str = "trajectory", supply: str = "entries", integration: str = "semi-implicit",
                   **options) -> ServoFit:
    """The servo identified from ``logs``: ``model`` fitted, or (``"auto"``) the candidate chosen by
    cross-validation within the training logs (the module docs); ``supply`` and ``integration`` are the
    replay's, or ``"auto"``: chosen with the model (every combination fitted on every fold). The logs with
    gain ``validation_kp`` are held out and scored (``held_out``)."""
    t0 = time.perf_counter()
    held: List[ServoLog] = []
    train = list(logs)
    if validation_kp is not None:
        train, held = hold_out_kp(train, validation_kp)
    models = tuple(candidates) if model == "auto" else (model,)
    for c in models:
        _free(c)
    for name, v, known in (("supply", supply, SUPPLIES), ("integration", integration, INTEGRATIONS)):
        if v != "auto" and v not in known:
            raise InputError(f"invalid {name} = {v!r}: expected auto or one of {', '.join(known)}")
    variants = [(s, i) for s in (SUPPLIES if supply == "auto" else (supply,))
                for i in (INTEGRATIONS if integration == "auto" else (integration,))]
    choices = [(m, s, i) for s, i in variants for m in models]
    cv: Dict[str, float] = {}
    if len(choices) == 1:
        chosen = choices[0]
    else:
        errors: Dict[Tuple[str, str, str], List[float]] = {c: [] for c in choices}
        for fold_train, fold_held in _folds(train, folds):
            for s, i in variants:
                chain: Dict[str, ServoParams] = {}
                for m in models:
                    f = fit_servo(fold_train, motor_name, m, supply=s, integration=i, _chain=chain, **options)
                    errors[(m, s, i)].append(score(f.params, fold_held))
        cv = {"/".join(c): float(np.mean(e)) for c, e in errors.items()}
        chosen = min(errors, key=lambda c: float(np.mean(errors[c])))
    fit = fit_servo(train, motor_name, chosen[0], supply=chosen[1], integration=chosen[2], **options)
    out = {f"cv_{c}": v for c, v in cv.items()}
    if held:
        out["held_out_mae"] = score(fit.params, held)
    meta = {"identified_from": sorted({g.kp for g in train}), "train_mae": fit.train_mae,
            "validation_kp": validation_kp, **out}
    params = fit.params.with_values({}, model=chosen[0], meta=meta)
    return ServoFit(params, fit.train_mae, fit.evaluations, time.perf_counter() - t0, out)
