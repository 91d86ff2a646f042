"""The one place where user values become numbers, with an error that names the field and the value."""
from __future__ import annotations

from typing import Tuple

import numpy as np

from ._errors import InputError


def number(name: str, value) -> float:
    """``value`` as a float, or an InputError naming ``name``."""
    try:
        return float(value)
    except (TypeError, ValueError):
        raise InputError(f"invalid {name} = {value!r}: expected a number") from None


def array(name: str, value) -> np.ndarray:
    """``value`` as a 1-D float array (contiguous; possibly the caller's own), or an InputError naming ``name``."""
    try:
        arr = np.ascontiguousarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"invalid {name}: expected numbers, got {value!r:.80}") from None
    if arr.ndim != 1:
        raise InputError(f"invalid {name}: expected a 1-D array, got shape {arr.shape}")
    return arr


def vector(name: str, value) -> Tuple[float, ...]:
    """``value`` as a tuple of floats (a 1-D sequence), or an InputError naming ``name``."""
    return tuple(float(v) for v in array(name, value))
