"""Exceptions raised by frictionlab.

Every error names the field and the offending value. ``ParameterError`` and ``InputError``
subclass :class:`ValueError`; ``SimulationError`` (a run blew up or chattered) subclasses
:class:`RuntimeError`. The first three are raised by the compiled core too.
"""
from ._core import InputError, ParameterError, SimulationError

__all__ = ["ParameterError", "InputError", "SimulationError", "StabilityWarning", "SaturationWarning"]


class StabilityWarning(UserWarning):
    """The sampled linear loop (the mass alone under the controller's linear part) is unstable: a run
    will most likely blow up. The message names the gains, the sample period and the largest pole."""


class SaturationWarning(UserWarning):
    """The loop's actuator clips the command but the adaptive compensator was not told its limit, so it
    will go on adapting while saturated (``AdaptiveGMS(u_max_n=...)`` pauses the laws there)."""

# Shown in tracebacks under the name users import them by (``frictionlab.ParameterError``), not the
# compiled module's private one.
for _e in (InputError, ParameterError, SimulationError):
    _e.__module__ = "frictionlab"
del _e
