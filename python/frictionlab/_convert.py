"""The one place where user values become numbers, with an error that names the field and the value."""
from __future__ import annotations

import functools
import math
import warnings
from typing import Tuple

import numpy as np

from ._errors import InputError


def number(name: str, value) -> float:
    """``value`` as a float, or a TypeError naming ``name`` (a string, None, a list: not a number)."""
    if isinstance(value, (str, bytes)):
        raise TypeError(f"invalid {name} = {value!r}: expected a number")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise TypeError(f"invalid {name} = {value!r}: expected a number") from None


def finite_number(name: str, value, *, positive: bool = False, non_negative: bool = False) -> float:
    """``value`` as a float that is finite (and > 0 or >= 0 if asked), or an InputError naming ``name``
    and the value (a bool is not a number here)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"invalid {name} = {value!r}: expected a finite number")
    if positive and not value > 0:
        raise InputError(f"invalid {name} = {value!r}: it must be > 0")
    if non_negative and not value >= 0:
        raise InputError(f"invalid {name} = {value!r}: it must be >= 0")
    return float(value)


def array(name: str, value) -> np.ndarray:
    """``value`` as a 1-D float array (contiguous; possibly the caller's own): a TypeError naming ``name``
    if it is not numbers, an InputError if it is not one-dimensional."""
    if isinstance(value, (str, bytes)):
        raise TypeError(f"invalid {name}: expected numbers, got {value!r:.80}")
    try:
        arr = np.ascontiguousarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"invalid {name}: expected numbers, got {value!r:.80}") from None
    if arr.ndim != 1:
        raise InputError(f"invalid {name}: expected a 1-D array, got shape {arr.shape}")
    return arr


def vector(name: str, value) -> Tuple[float, ...]:
    """``value`` as a tuple of floats (a 1-D sequence), or an InputError naming ``name``."""
    return tuple(float(v) for v in array(name, value))


def take(d, allowed, where: str) -> dict:
    """``d`` if it is a table with no key outside ``allowed``, or an InputError naming the first unknown key."""
    if not isinstance(d, dict):
        raise InputError(f"invalid {where}: expected a table/object, got {d!r:.60}")
    unknown = sorted(set(d) - set(allowed))
    if unknown:
        raise InputError(f"invalid {where}: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(allowed))})")
    return d


def renamed(**old_to_new):
    """A function whose keywords ``old`` are now ``new`` (names carry their unit: ``t_end`` is
    ``t_end_s``): the old name still works, with a DeprecationWarning; both at once is a TypeError."""
    def wrap(f):
        @functools.wraps(f)
        def g(*args, **kwargs):
            for old, new in old_to_new.items():
                if old in kwargs:
                    if new in kwargs:
                        raise TypeError(f"{f.__name__}() got both {new}= and its old name {old}=")
                    warnings.warn(f"{f.__name__}({old}=...) is deprecated: use {new}=...", DeprecationWarning,
                                  stacklevel=2)
                    kwargs[new] = kwargs.pop(old)
            return f(*args, **kwargs)
        g.renamed = dict(old_to_new)
        return g
    return wrap
