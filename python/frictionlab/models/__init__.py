"""The friction models, their Stribeck curves and parameters, the terms any model can take, and the plant.

The lowest room of the house: it imports only the compiled core. No model knows how it is identified
(the search spaces live in :mod:`frictionlab.identify`, keyed by the model's kind).
"""
from .friction import (FRICTION_MODELS, GMS, MODELS, SLIP_LAWS, Dahl, ElastoPlastic, ExponentialStribeck,
                       FrictionModel, LuGre, MaxwellSlip, Parameter, Payload, Plant, PolynomialStribeck,
                       StaticFriction)
from .terms import TERMS_PARAMETERS, Terms, WithTerms

__all__ = ["ExponentialStribeck", "PolynomialStribeck", "GMS", "LuGre", "Dahl", "ElastoPlastic", "MaxwellSlip",
           "StaticFriction", "FrictionModel", "FRICTION_MODELS", "MODELS", "Parameter", "Plant", "Payload", "SLIP_LAWS",
           "Terms", "WithTerms", "TERMS_PARAMETERS"]
