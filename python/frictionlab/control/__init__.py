"""Closed-loop control: the controllers and their registry, sensing and actuation, the references, and
:func:`track`, which runs a plant under a controller.

``frictionlab.control`` keeps every name it had as one module (user scripts import from it).
"""
from .controllers import CONTROLLER_PARAMETERS, Controller  # noqa: F401  (importable, not in __all__)
from .loop import Actuation, Sensing, sampled_loop_poles
from .references import Reference  # noqa: F401
from .adaptive_model import AdaptiveModel, adaptive_model_rule
from .closed_loop import (CONTROLLERS, DEFAULT_SAMPLE_S, DOB, PAPER_ADAPTATION, PID, REFERENCE_T_END,
                          AdaptationStage, AdaptiveGMS, ControllerEntry, FrictionFeedforward, FriedlandPark,
                          LuGreObserver, ModelBased, Multisine, Oracle, Ramp, RandomSteps, Recorded, SpeedSweep,
                          Step, TrackingResult, Triangle, adapt_first, adapt_in_stages, dob_cutoff_rule,
                          make_controller, named_reference, track)

__all__ = ["PID", "DOB", "FrictionFeedforward", "FriedlandPark", "dob_cutoff_rule", "Oracle", "ModelBased",
           "LuGreObserver", "AdaptiveGMS", "AdaptiveModel", "adaptive_model_rule", "Step", "RandomSteps", "Ramp", "Triangle", "Multisine", "SpeedSweep",
           "Recorded", "TrackingResult", "track", "adapt_first", "adapt_in_stages", "AdaptationStage",
           "PAPER_ADAPTATION", "DEFAULT_SAMPLE_S", "CONTROLLERS", "ControllerEntry", "make_controller", "named_reference", "REFERENCE_T_END", "Sensing", "Actuation",
           "sampled_loop_poles"]
