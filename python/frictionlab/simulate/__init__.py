"""Simulation in open loop and under prescribed motion, the result objects and their plots, and the slow
reference solvers the core is checked against (:mod:`frictionlab.simulate.reference`)."""
from .open_loop import (DEFAULT_DT_S, MAX_RATE_TIMES_STEP, ForceProfile, InitialState, simulate, simulate_batch,
                        simulate_feedback, simulate_motion)
from .result import Columns, MotionResult, SimulationResult, SwitchLog, TrackingResult, rms_between

__all__ = ["simulate", "simulate_motion", "simulate_batch", "simulate_feedback", "ForceProfile", "InitialState",
           "DEFAULT_DT_S", "MAX_RATE_TIMES_STEP", "SimulationResult", "MotionResult", "SwitchLog", "TrackingResult",
           "Columns", "rms_between"]
