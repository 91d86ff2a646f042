"""The paper's figures and table, each a module with ``compute(...)`` and ``plot(data, ax=None)``.

:func:`reproduce` runs them all into a folder (``frictionlab reproduce --out DIR``).
"""
from .reproduce import reproduce

__all__ = ["reproduce"]
