"""Reading and writing the files of the command line: force profiles, parameter files.

Parameter files (TOML or JSON) take one of two layouts; unknown keys are an error, so a
typo is never silently ignored.

Layout 1, frictionlab's own (every key optional; the paper's value where left out)::

    [plant]
    mass_kg = 1.0

    [friction]
    stiffness_n_per_m = [1.0e4, 7.0e3, 5.0e3, 3.0e3]
    alpha = [0.25, 0.25, 0.25, 0.25]
    c_n_per_s = 24.0
    viscous_n_s_per_m = 0.0          # optional viscous term
    slip_law = "paper"               # or "al-bender-2005"

    [friction.stribeck]
    kind = "exponential"             # F_C + (F_S - F_C) exp(-(|v|/V_S)^shape)
    coulomb_n = 0.2
    static_n = 1.05
    stribeck_velocity_m_per_s = 9.8e-4
    shape = 0.78
    # or: kind = "polynomial", coefficients = [...], speed_limits_m_per_s = [lo, hi]

``model`` in ``[friction]`` names the friction model: ``"gms"`` (the default, above),
``"lugre"``, ``"dahl"``, ``"elasto-plastic"``, ``"maxwell-slip"`` or ``"static"`` (a
``[friction.stribeck]`` and an optional ``viscous_n_s_per_m``). Their parameters (each
required, except a viscous term, 0 when left out, and LuGre's micro-damping velocity)::

    [friction]                       # LuGre (Canudas de Wit et al. 1995)
    model = "lugre"
    sigma0_n_per_m = 1e5
    sigma1_n_s_per_m = 316.2
    viscous_n_s_per_m = 0.4          # sigma2
    micro_damping_velocity_m_per_s = 1e-4   # optional: sigma1(v) = sigma1 exp(-(v/v_d)^2)
    [friction.stribeck]              # g(v), as above; the 1995 benchmark's has shape = 2
    kind = "exponential"
    coulomb_n = 1.0
    static_n = 1.5
    stribeck_velocity_m_per_s = 1e-3
    shape = 2.0

    [friction]                       # Dahl (1968)
    model = "dahl"
    sigma0_n_per_m = 1e5
    coulomb_n = 1.0

    [friction]                       # elasto-plastic (Dupont et al. 2002); and a [friction.stribeck]
    model = "elasto-plastic"
    sigma0_n_per_m = 1e5
    sigma1_n_s_per_m = 316.2
    viscous_n_s_per_m = 0.4
    breakaway_deflection_m = 5e-6    # z_ba, below min g(v)/sigma0

    [friction]                       # Maxwell-slip (Lampaert et al. 2003)
    model = "maxwell-slip"
    stiffness_n_per_m = [1e4, 5e3]
    thresholds_n = [0.2, 0.3]        # W_i

Layout 2, what ``frictionlab identify`` writes (JSON)::

    {"k": [...], "alpha": [...], "C": 24.0,
     "stribeck": {"F_C": 0.2, "F_S": 1.05, "V_S": 9.8e-4, "sigma_S": 0.78},
     "mass_kg": 1.0, "rms_error": ...}
"""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from typing import Tuple

import numpy as np

from .._convert import take
from .._errors import InputError, ParameterError
from ..models.axis import linear_names, rotary_name, rotary_names
from ..models.friction import GMS, MODELS, ExponentialStribeck, Payload, Plant
from ..models.terms import WithTerms
from .table import read_csv_columns

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["read_force_csv", "read_csv_columns", "load_plant", "plant_to_dict", "plant_from_dict"]


def read_force_csv(path) -> Tuple[np.ndarray, np.ndarray]:
    """A FORCE.csv: header ``t,u``; t starts at 0 and strictly increases; at least two rows."""
    cols = read_csv_columns(path, ["t", "u"])
    t, u = cols["t"], cols["u"]
    if len(t) < 2:
        raise InputError(f"invalid {path}: {len(t)} data row(s); at least 2 are needed (the run ends at the last t)")
    if t[0] != 0.0:
        raise InputError(f"invalid {path}: row 1, column 't': the profile must start at t = 0, not {t[0]!r}")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        r = int(bad[0]) + 2
        raise InputError(f"invalid {path}: row {r}, column 't': {t[r - 1]!r} does not exceed the previous time "
                         f"{t[r - 2]!r}; times must strictly increase")
    return t, u


#: The friction models a parameter file may name (``model = ...``), the model registry's; the default is "gms".
KNOWN_MODELS = tuple(MODELS)


def _check_model(d: dict, where: str, only_gms: bool = False) -> str:
    model = d.get("model", "gms")
    known = ("gms",) if only_gms else KNOWN_MODELS
    if model not in known:
        extra = "; this layout describes GMS only (use the [plant]/[friction] layout)" if only_gms else ""
        raise InputError(f"invalid {where}: model = {model!r}; the known models are "
                         f"{', '.join(repr(m) for m in known)}{extra}")
    return model


def plant_from_dict(data: dict, where: str = "parameters") -> Plant:
    """Build a plant from either parameter layout (see the module docs). ``axis = "rotary"`` at the top
    of layout 1: the fields in rotary units (:mod:`frictionlab.models.axis`)."""
    paper = GMS.paper()
    if not isinstance(data, dict):
        raise InputError(f"invalid {where}: expected a table of parameters, not {type(data).__name__}")
    axis = data.get("axis", "linear")
    if "axis" in data:
        if "k" in data or "C" in data:
            raise InputError(f"invalid {where}: axis applies to layout 1 ([plant] and [friction]), not to layout 2")
        data = {k: v for k, v in data.items() if k != "axis"}
    data = linear_names(data, axis, where)
    if "k" in data or "C" in data:
        take(data, {"k", "alpha", "C", "stribeck", "mass_kg", "rms_error", "viscous_n_s_per_m", "heldout_rms_error",
                     "method", "blocks", "normalised_rms_error", "seed", "evaluations", "smooth_s", "model",
                     "mass_interval_kg", "intervals", "heldout_normalised_rms_error", "data"}, where)
        _check_model(data, where, only_gms=True)
        s = take(data.get("stribeck", {}), {"F_C", "F_S", "V_S", "sigma_S"}, f"{where}: stribeck")
        ps = paper.stribeck
        curve = ExponentialStribeck(coulomb_n=s.get("F_C", ps.coulomb_n), static_n=s.get("F_S", ps.static_n),
                                    stribeck_velocity_m_per_s=s.get("V_S", ps.stribeck_velocity_m_per_s),
                                    shape=s.get("sigma_S", ps.shape))
        friction = GMS(stiffness_n_per_m=data.get("k", paper.stiffness_n_per_m),
                       alpha=data.get("alpha", paper.alpha), c_n_per_s=data.get("C", paper.c_n_per_s),
                       stribeck=curve, viscous_n_s_per_m=data.get("viscous_n_s_per_m", 0.0))
        return Plant(mass_kg=data.get("mass_kg", 1.0), friction=friction)
    take(data, {"plant", "friction", "fit"}, where)  # fit: what identify reports of the fit, not read
    p = take(data.get("plant", {}), {"mass_kg", "payload_time_s", "payload_added_mass_kg"}, f"{where}: [plant]")
    f = data.get("friction", {})
    if not isinstance(f, dict):
        raise InputError(f"invalid {where}: [friction] must be a table")
    model = _check_model(f, f"{where}: [friction]")
    payload = None
    if "payload_time_s" in p or "payload_added_mass_kg" in p:
        missing = [k for k in ("payload_time_s", "payload_added_mass_kg") if k not in p]
        if missing:
            raise InputError(f"invalid {where}: [plant] has a payload without {missing[0]!r}")
        payload = Payload(time_s=p["payload_time_s"], added_mass_kg=p["payload_added_mass_kg"])
    try:
        friction = WithTerms.from_dict(f, where) if "terms" in f else MODELS[model].from_dict(f, where)
        return Plant(mass_kg=p.get("mass_kg", 1.0), friction=friction, payload=payload, axis=axis)
    except (InputError, ParameterError) as e:
        if axis == "linear":
            raise
        raise type(e)(_in_rotary_names(str(e))) from None


def _in_rotary_names(message: str) -> str:
    """A model's error about a rotary file's field, in the file's own names (``map_period_m`` ->
    ``map_period_rad``): the model checks the linear names the file was translated to."""
    return re.sub(r"(?<=invalid )([a-z_0-9.]+)", lambda m: rotary_name(m.group(1)), message)


def read_text(path) -> str:
    """A file's text, or an error naming the file and why it cannot be read."""
    try:
        return Path(path).read_text()
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}") from None


def load_plant(path, *, require_mass: bool = False) -> Plant:
    """Read a parameter file (``.toml`` or ``.json``, either layout) into a :class:`Plant`.
    ``require_mass``: a file that does not give ``mass_kg`` is an error (a compensator that starts an
    estimate from it), not the default 1 kg."""
    path = Path(path)
    text = read_text(path)
    try:
        if path.suffix.lower() == ".json":
            data = json.loads(text)
        elif path.suffix.lower() == ".toml":
            data = tomllib.loads(text)
        else:
            raise InputError(f"invalid {path}: expected a .toml or .json file")
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as e:
        raise InputError(f"invalid {path}: not valid {path.suffix[1:].upper()}: {e}") from None
    if not isinstance(data, dict):
        raise InputError(f"invalid {path}: the top level must be a table/object")
    if require_mass:
        plant_table = data.get("plant", {}) if "plant" in data else data
        if not isinstance(plant_table, dict) or "mass_kg" not in plant_table:
            raise InputError(f"invalid {path}: no mass_kg ({'[plant] mass_kg' if 'plant' in data or 'friction' in data else 'mass_kg'}); "
                             f"the adaptive model-based compensator starts its mass estimate from the identified mass")
    return plant_from_dict(data, where=str(path))


def plant_to_dict(plant: Plant) -> dict:
    """Layout 1 as a dict (JSON-serialisable), for any friction model; a rotary plant's with ``axis`` and
    its fields in rotary units."""
    p = {"mass_kg": plant.mass_kg}
    if plant.payload is not None:
        p.update(payload_time_s=plant.payload.time_s, payload_added_mass_kg=plant.payload.added_mass_kg)
    d = {"plant": p, "friction": plant.friction.to_dict()}
    return d if plant.axis == "linear" else {"axis": plant.axis, **rotary_names(d)}
