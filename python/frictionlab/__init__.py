"""frictionlab: friction modelling, identification and compensation for precision motion control.

The numerics run in a Rust core; this package is the front: validated models, numpy in
and out, result objects with plots, the command line and the paper's reproduction.
"""
from . import emps
from ._errors import InputError, ParameterError, SaturationWarning, SimulationError, StabilityWarning
from .control import (CONTROLLERS, DEFAULT_SAMPLE_S, DOB, PAPER_ADAPTATION, PID, REFERENCE_T_END, Actuation,
                      AdaptationStage, AdaptiveGMS, AdaptiveModel, ControllerEntry, FrictionFeedforward, FriedlandPark,
                      LuGreObserver, ModelBased, Multisine, Oracle, Ramp, RandomSteps, Recorded, Sensing, SpeedSweep,
                      Step, TrackingResult, Triangle, adapt_first, adapt_in_stages, adaptive_model_rule, dob_cutoff_rule, make_controller,
                      named_reference, sampled_loop_poles, track)
from .drive import export
from .experiments import Replay, replay
from .identify import (IdentificationResult, InverseFit, Prediction, compare_models, compare_on_record,
                       fit_exponential_stribeck, fit_polynomial, fit_polynomial_stribeck, identify_gms,
                       identify_inverse, identify_model, predict_force)
from .io import export_fmu, fmu
from .models import (FRICTION_MODELS, GMS, SLIP_LAWS, Dahl, ElastoPlastic, ExponentialStribeck, LuGre, MaxwellSlip,
                     Payload, Plant, PolynomialStribeck, StaticFriction, Terms, WithTerms)
from .simulate import (DEFAULT_DT_S, ForceProfile, InitialState, MotionResult, SimulationResult, SwitchLog, simulate,
                       simulate_batch, simulate_feedback, simulate_motion)

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_DT_S", "ExponentialStribeck", "ForceProfile", "GMS", "LuGre", "Dahl", "ElastoPlastic", "MaxwellSlip",
    "StaticFriction", "FRICTION_MODELS", "Terms", "WithTerms", "InitialState", "InputError", "MotionResult",
    "ParameterError", "SaturationWarning", "StabilityWarning", "Payload", "Plant", "PolynomialStribeck", "SLIP_LAWS", "SimulationError", "SimulationResult", "SwitchLog",
    "simulate", "simulate_motion", "simulate_batch", "simulate_feedback", "DEFAULT_SAMPLE_S", "PID", "DOB", "FrictionFeedforward", "FriedlandPark", "dob_cutoff_rule", "AdaptiveGMS", "AdaptiveModel", "adaptive_model_rule", "ModelBased", "LuGreObserver", "Oracle", "Step", "RandomSteps", "Ramp",
    "Triangle", "Multisine", "SpeedSweep", "Recorded", "Sensing", "Actuation", "TrackingResult", "track", "sampled_loop_poles", "adapt_first", "adapt_in_stages", "AdaptationStage", "PAPER_ADAPTATION",
    "fit_polynomial", "CONTROLLERS", "ControllerEntry", "make_controller", "named_reference", "REFERENCE_T_END",
    "identify_gms", "identify_model", "compare_models", "IdentificationResult", "fit_exponential_stribeck", "fit_polynomial_stribeck",
    "emps", "identify_inverse", "predict_force", "InverseFit", "Prediction", "replay", "Replay", "compare_on_record",
    "fmu", "export_fmu", "export",
]
