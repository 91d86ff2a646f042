"""frictionlab: friction modelling, identification and compensation for precision motion control.

The numerics run in a Rust core; this package is the front: validated models, numpy in
and out, result objects with plots, the command line and the paper's reproduction.
"""
from ._errors import InputError, ParameterError, SaturationWarning, SimulationError, StabilityWarning
from .models import (FRICTION_MODELS, GMS, SLIP_LAWS, Dahl, ElastoPlastic, ExponentialStribeck, LuGre, MaxwellSlip, Payload, Plant,
                     StaticFriction,
                     PolynomialStribeck)
from .terms import Terms, WithTerms
from .result import MotionResult, SimulationResult, SwitchLog
from .loop import Actuation, Sensing, sampled_loop_poles
from .control import (CONTROLLERS, DOB, DEFAULT_SAMPLE_S, FrictionFeedforward, FriedlandPark, dob_cutoff_rule, PAPER_ADAPTATION, PID, REFERENCE_T_END, AdaptationStage, AdaptiveGMS,
                      ControllerEntry, LuGreObserver, ModelBased, Multisine, Oracle, Ramp, RandomSteps, Recorded,
                      SpeedSweep, Step, TrackingResult, Triangle, adapt_first, adapt_in_stages, make_controller,
                      named_reference, track)
from .simulate import (DEFAULT_DT_S, ForceProfile, InitialState, simulate, simulate_batch, simulate_feedback,
                       simulate_motion)
from .identify import IdentificationResult, fit_exponential_stribeck, fit_polynomial_stribeck, identify_gms
from .stribeck_fit import fit_polynomial
from .model_selection import compare_models, identify_model
from . import emps
from .inverse import InverseFit, Prediction, identify_inverse, predict_force
from .replay import Replay, replay
from .record_compare import compare_on_record
from . import fmu
from .fmu import export_fmu

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_DT_S", "ExponentialStribeck", "ForceProfile", "GMS", "LuGre", "Dahl", "ElastoPlastic", "MaxwellSlip",
    "StaticFriction", "FRICTION_MODELS", "Terms", "WithTerms", "InitialState", "InputError", "MotionResult",
    "ParameterError", "SaturationWarning", "StabilityWarning", "Payload", "Plant", "PolynomialStribeck", "SLIP_LAWS", "SimulationError", "SimulationResult", "SwitchLog",
    "simulate", "simulate_motion", "simulate_batch", "simulate_feedback", "DEFAULT_SAMPLE_S", "PID", "DOB", "FrictionFeedforward", "FriedlandPark", "dob_cutoff_rule", "AdaptiveGMS", "ModelBased", "LuGreObserver", "Oracle", "Step", "RandomSteps", "Ramp",
    "Triangle", "Multisine", "SpeedSweep", "Recorded", "Sensing", "Actuation", "TrackingResult", "track", "sampled_loop_poles", "adapt_first", "adapt_in_stages", "AdaptationStage", "PAPER_ADAPTATION",
    "fit_polynomial", "CONTROLLERS", "ControllerEntry", "make_controller", "named_reference", "REFERENCE_T_END",
    "identify_gms", "identify_model", "compare_models", "IdentificationResult", "fit_exponential_stribeck", "fit_polynomial_stribeck",
    "emps", "identify_inverse", "predict_force", "InverseFit", "Prediction", "replay", "Replay", "compare_on_record",
    "fmu", "export_fmu",
]
