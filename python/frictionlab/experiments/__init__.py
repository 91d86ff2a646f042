"""Experiments on a simulated rig (:mod:`.rig`), replays of a stage's closed loop (:mod:`.replay`) and the
demo (:mod:`.demo`)."""
from .replay import Replay, replay, rig_controller
from .rig import EXPERIMENTS, describe, experiment, run_rig

__all__ = ["Replay", "replay", "rig_controller", "EXPERIMENTS", "describe", "experiment", "run_rig"]
