"""Closed-loop tracking: :func:`track` runs a controller (:mod:`frictionlab.controllers`) on a plant
following a reference (:mod:`frictionlab.trajectories`); :func:`adapt_first` and
:func:`adapt_in_stages` run the adaptive compensator's learning before a measurement.

The controllers and references are re-exported here, where they were defined before.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from .._convert import renamed
from .._core import AdaptiveTruth, InitialState as CoreInitialState, simulate_closed_loop
from .._core import DEFAULT_SAMPLE_S as CORE_DEFAULT_SAMPLE_S
from .._errors import InputError, SaturationWarning, SimulationError, StabilityWarning
from ..identify.steady import fit_polynomial
from ..models.friction import GMS, ExponentialStribeck, Plant
from ..simulate.open_loop import InitialState
from ..simulate.result import TrackingResult
from .controllers import (CONTROLLERS, DOB, PID, FrictionFeedforward, FriedlandPark, dob_cutoff_rule, AdaptiveGMS,
                          Controller, ControllerEntry, LuGreObserver, ModelBased, Oracle, make_controller)
from .adaptive_model import ESTIMATES as ESTIMATE_TERMS
from .loop import Actuation, Sensing, sampled_loop_poles
from .references import (REFERENCE_T_END, Multisine, RandomSteps, Ramp, Recorded, Reference, SpeedSweep, Step,
                         Triangle, named_reference)

__all__ = ["PID", "DOB", "FrictionFeedforward", "FriedlandPark", "dob_cutoff_rule", "Oracle", "ModelBased", "LuGreObserver", "AdaptiveGMS", "Step", "RandomSteps", "Ramp", "Triangle",
           "Multisine", "SpeedSweep", "Recorded", "TrackingResult", "track", "adapt_first", "adapt_in_stages",
           "AdaptationStage", "PAPER_ADAPTATION", "DEFAULT_SAMPLE_S", "CONTROLLERS", "ControllerEntry",
           "make_controller", "named_reference", "REFERENCE_T_END"]

#: The controller classes' names, for messages.
CONTROLLER_CLASSES = ("PID", "DOB", "FrictionFeedforward", "FriedlandPark", "Oracle", "ModelBased", "LuGreObserver", "AdaptiveGMS",
                      "AdaptiveModel")

#: Controller sample period [s]: 10 kHz (docs/paper-notes.md: 5e-5 and 1e-5 change the results little).
DEFAULT_SAMPLE_S: float = CORE_DEFAULT_SAMPLE_S



def _stability_note(plant: Plant, controller, sample_s: float, actuation: Optional[Actuation]) -> Optional[str]:
    """Why the run will likely blow up, if the sampled linear loop is unstable; else None (and None for a
    sample period the core will reject with its own error)."""
    if not (np.isfinite(sample_s) and sample_s > 0):
        return None
    kp, kd, ki = controller.linear_gains(plant)
    delay = 0 if actuation is None else int(actuation.delay_samples)
    rho = float(np.max(np.abs(sampled_loop_poles(plant.mass_kg, kp, kd, ki, sample_s, delay))))
    if rho < 1.0:
        return None
    return (f"the sampled linear loop is unstable: kp = {kp:g}, kd = {kd:g}, ki = {ki:g} on m = {plant.mass_kg:g} kg "
            f"sampled every {sample_s:g} s" + (f" with {delay} samples of delay" if delay else "")
            + f" has a pole at |z| = {rho:.3g} (friction left out); lower the gains or the sample period")


def _truth(plant: Plant, c: AdaptiveGMS) -> Optional["AdaptiveTruth"]:
    """The plant's true parameters in the compensator's parameterisation (the simulation crate's truth
    room composes them), from the least-squares polynomial of a plain GMS plant's exponential curve on Ω:
    None for any other plant."""
    f = plant.friction
    if not isinstance(f, GMS) or not isinstance(f.stribeck, ExponentialStribeck):
        return None
    try:
        beta, _, _ = fit_polynomial(f.stribeck, c.order, c.speed_interval_m_per_s)
    except InputError:
        return None  # an invalid Ω: the core rejects it with the controller's own field name
    return AdaptiveTruth.of_plant(plant._handle, c._handle, [float(b) for b in beta])


@renamed(t_end="t_end_s", dt="dt_s")
def track(plant: Plant, controller: Controller, reference: Reference, *, t_end_s: float,
          sample_s: float = DEFAULT_SAMPLE_S, dt_s: Optional[float] = None, record_every: int = 1,
          sensing: Optional[Sensing] = None, actuation: Optional[Actuation] = None,
          progress: bool = False, description: str = "", initial: Optional["InitialState"] = None) -> TrackingResult:
    """Run ``controller`` on ``plant`` following ``reference`` for ``t_end`` seconds.

    The controller runs every ``sample_s`` with a zero-order hold on u; the plant is integrated
    with steps of at most ``dt`` (default: ``sample_s``) and located switches. ``sensing`` and
    ``actuation`` put a drive's encoder, velocity estimate, delay and output limits between the two
    (default: ideal). ``initial``: the plant's state at t = 0 (a :class:`frictionlab.InitialState`;
    default at rest at 0).
    ``progress=True`` shows a progress bar on a terminal.

    Examples
    --------
    >>> import frictionlab as fl
    >>> r = fl.track(fl.Plant.paper(), fl.PID.paper_pd(), fl.Step(1e-4), t_end_s=0.5)
    >>> bool(1e-7 < abs(r.error[-1]) < 1e-4)    # PD keeps a steady-state error
    True
    """
    if not isinstance(plant, Plant):
        raise TypeError(f"invalid plant = {plant!r:.60}: expected a frictionlab.Plant")
    if not hasattr(controller, "_core"):
        raise TypeError(f"invalid controller = {controller!r:.60}: expected one of {', '.join(CONTROLLER_CLASSES)}")
    if not hasattr(reference, "_core"):
        raise TypeError(f"invalid reference = {reference!r:.60}")
    if sensing is not None and not isinstance(sensing, Sensing):
        raise TypeError(f"invalid sensing = {sensing!r:.60}: expected a frictionlab.Sensing")
    if actuation is not None and not isinstance(actuation, Actuation):
        raise TypeError(f"invalid actuation = {actuation!r:.60}: expected a frictionlab.Actuation")

    if initial is not None and not isinstance(initial, InitialState):
        raise TypeError(f"invalid initial = {initial!r:.60}: expected a frictionlab.InitialState")
    if hasattr(controller, "check_sample"):
        controller.check_sample(float(sample_s))
    t_end = float(t_end_s)
    if plant.payload is not None and not 0.0 <= plant.payload.time_s <= t_end:
        raise InputError(f"invalid payload time_s = {plant.payload.time_s:g}: outside the run [0, {t_end:g}] s "
                         f"(the mass would never change)")
    dt = float(sample_s if dt_s is None else dt_s)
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
        d = simulate_closed_loop(plant._handle, controller._core(plant), reference._core(t_end), t_end=t_end,
                                       sample=float(sample_s), dt=dt, record_every=int(record_every), truth=truth,
                                       sensing=None if sensing is None else sensing._core(),
                                       actuation=None if actuation is None else actuation._core(), progress=cb,
                                       initial=None if initial is None else
                                       CoreInitialState(float(initial.x_m), float(initial.v_m_per_s),
                                                          initial._states()))
    except SimulationError as e:
        if unstable:
            raise SimulationError(f"{e}; {unstable}") from None
        raise
    finally:
        if bar is not None:
            bar.close()
    # every signal is a row of one (columns, samples) array from Rust, a view without a copy; V (eq. 32)
    # and its bound Δ come completed from the truth room
    est = {k: d["extra"][j] for j, k in enumerate(d["extra_names"])}
    terms = {k: d["terms"][j] for j, k in enumerate(d["term_names"])}
    for k in ESTIMATE_TERMS:  # the adaptive model-based compensator's estimates ride as terms, not forces
        if k in terms:
            est[k] = terms.pop(k)
    bound = d.get("delta_bound_n")
    return TrackingResult(time=d["t"], x_ref=d["x_ref"], v_ref=d["v_ref"], x=d["x"], v=d["v"], u=d["u"],
                          friction=d["friction"], terms=terms,
                          estimates=est, final_estimates=d.get("estimates"),
                          plant_flags=d["flags"], plant_states=d["states"],
                          state_names=tuple(d["state_names"]), flag_names=tuple(d["flag_names"]),
                          x_measured=d["x_measured"], v_measured=d["v_measured"], u_command=d["u_command"],
                          delta_bound_n=bound, plant_steps=int(d["steps"]), a_ref=d["a_ref"], axis=plant.axis)


def adapt_first(plant: Plant, controller: AdaptiveGMS, seconds: float, *, reference: Optional[Reference] = None,
                sample_s: float = DEFAULT_SAMPLE_S, sensing: Optional[Sensing] = None,
                actuation: Optional[Actuation] = None, progress: bool = False) -> Tuple[AdaptiveGMS, TrackingResult]:
    """Adapt on a persistently exciting multisine for ``seconds`` (the paper's "after convergence"), under
    ``sensing`` and ``actuation`` as :func:`track` takes them.

    Returns the controller carrying the learned estimates, and the adaptation run.
    """
    run = track(plant, controller, reference or Multisine(), t_end_s=seconds, sample_s=sample_s,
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
        plant_flags=np.concatenate([r.plant_flags for r in runs], axis=1),
        plant_states=np.concatenate([r.plant_states for r in runs], axis=1),
        state_names=runs[0].state_names, flag_names=runs[0].flag_names,
        delta_bound_n=max(bounds) if bounds else None,
        plant_steps=sum(r.plant_steps for r in runs) if all(r.plant_steps is not None for r in runs) else None,
        a_ref=np.concatenate([r.a_ref for r in runs]) if all(r.a_ref is not None for r in runs) else None,
        axis=runs[0].axis)
