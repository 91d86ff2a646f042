"""Linear and rotary axes: the same equations (``m x'' = u − F`` and ``J θ'' = τ − T``), other units.

Internally every quantity carries its linear name (``mass_kg``, ``coulomb_n``,
``stribeck_velocity_m_per_s``); a plant, a record and a parameter file say which axis they are on.
A rotary parameter file names its fields in rotary units (:func:`rotary_name`: ``inertia_kg_m2``,
``coulomb_n_m``, ``stribeck_velocity_rad_per_s``, ``stiffness_n_m_per_rad``, ...), and a file that
mixes the two is a named error (:func:`linear_names`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

from .._errors import InputError

__all__ = ["AXES", "Units", "UNITS", "rotary_name", "linear_name", "rotary_names", "linear_names"]

#: The kinds of axis.
AXES = ("linear", "rotary")


@dataclass(frozen=True)
class Units:
    """What a quantity is called on an axis, and its unit: for messages, plots and reports."""

    position: str
    velocity: str
    force: str
    mass_name: str
    mass: str
    force_name: str
    time: str = "s"


#: The units of each axis.
UNITS = {"linear": Units(position="m", velocity="m/s", force="N", mass_name="mass", mass="kg", force_name="force"),
         "rotary": Units(position="rad", velocity="rad/s", force="N·m", mass_name="inertia", mass="kg·m²",
                         force_name="torque")}

#: (linear suffix, rotary suffix), the longest first: the order a name is matched in.
_SUFFIXES: Tuple[Tuple[str, str], ...] = (
    ("_n_s_per_m", "_n_m_s_per_rad"), ("_n_per_m", "_n_m_per_rad"), ("_m_per_s2", "_rad_per_s2"),
    ("_m_per_s", "_rad_per_s"), ("_n_per_s", "_n_m_per_s"), ("_n", "_n_m"), ("_m", "_rad"),
)
#: Whole names that change.
_NAMES = {"mass_kg": "inertia_kg_m2", "payload_added_mass_kg": "payload_added_inertia_kg_m2",
          "mass_interval_kg": "inertia_interval_kg_m2", "mass_std_joint": "inertia_std_joint"}
_LINEAR_OF = {v: k for k, v in _NAMES.items()}


def rotary_name(name: str) -> str:
    """A field's name in a rotary file (its linear name's units replaced; others unchanged)."""
    if name in _NAMES:
        return _NAMES[name]
    base, bracket = (name.split("[", 1) + [""])[:2]
    for lin, rot in _SUFFIXES:
        if base.endswith(lin):
            return base[: -len(lin)] + rot + (f"[{bracket}" if bracket else "")
    return name


def _is_rotary(base: str) -> bool:
    return base in _LINEAR_OF or any(base.endswith(rot) for _, rot in _SUFFIXES)


def _is_linear(base: str) -> bool:
    if base in _NAMES:
        return True
    for lin, rot in _SUFFIXES:
        if base.endswith(rot):
            return False
        if base.endswith(lin):
            return True
    return False


def linear_name(name: str, where: str = "parameters") -> str:
    """A rotary file's field name as the linear name the models take; a linear name in a rotary file is
    an error that names it."""
    base = name.split("[", 1)[0]
    if base in _LINEAR_OF:
        return _LINEAR_OF[base]
    for lin, rot in _SUFFIXES:
        if base.endswith(rot):
            return base[: -len(rot)] + lin + name[len(base):]
    if _is_linear(base):
        raise InputError(f"invalid {where}: {name!r} is a linear field in a rotary file (axis = 'rotary'; its "
                         f"rotary name is {rotary_name(name)!r})")
    return name


def _walk(d, rename):
    if isinstance(d, dict):
        return {rename(k): _walk(v, rename) for k, v in d.items()}
    if isinstance(d, list):
        return [_walk(v, rename) for v in d]
    return d


def rotary_names(d: dict) -> dict:
    """A parameter file's dict (every nested table) with rotary field names."""
    return _walk(d, rotary_name)


def linear_names(d: dict, axis: str, where: str = "parameters") -> dict:
    """A parameter file's dict read on ``axis``: a rotary file's names translated to the linear ones;
    a rotary name in a linear file, or a linear one in a rotary file, is an error naming the field."""
    if axis not in AXES:
        raise InputError(f"invalid {where}: axis = {axis!r}; expected one of {', '.join(AXES)}")
    if axis == "rotary":
        return _walk(d, lambda k: linear_name(k, where))

    def check(k):
        if _is_rotary(k.split("[", 1)[0]):
            raise InputError(f"invalid {where}: {k!r} is a rotary field in a linear file (add axis = 'rotary' to "
                             f"read it as one)")
        return k
    return _walk(d, check)
