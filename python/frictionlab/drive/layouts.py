"""The position map as an ODrive's anticogging map, and the identified model as a C header for the C
ABI's init functions.

**ODrive.** Two firmwares, each its own layout (:data:`ODRIVE_FIRMWARES`):

* ``fork-54611550``: the firmware the project's ODrive records come from (the fork gchenfc/ODrive at
  commit 54611550, ``Firmware/MotorControl/controller.hpp``): ``float cogging_map[8192]``, amperes of
  Iq indexed by the position in encoder counts modulo the CPR and added to Iq; written entry by entry
  over USB with ``axis.controller.write_anticogging_map(index, value)``. Entry i is the map at count
  ``i + ½`` (the firmware truncates the position to its count).
* ``mainline``: later mainline firmware (0.5.x): ``cogging_map[3600]``, indexed by the position in
  turns times 3600 (truncated), holding a torque in N·m (the calibration stores the velocity
  integrator's torque). In the mainline sources read for this export no function writes an entry over
  USB (the map is measured by ``start_anticogging_calibration()`` and saved with the configuration),
  so this layout is written as a CSV and a C array for a firmware build, not as odrivetool lines.

The map's period must divide one revolution (2π/m rad, m whole): a cogging map repeats per turn.
Units: the model's torque unit is what it was identified in; ``current_units=True`` says it is the
drive's current (u = Iq, as the ODrive spin-ups are identified), otherwise ``torque_constant`` (N·m/A)
converts between N·m and A as the layout needs.

**C header.** The model as the C ABI's ``FlModel`` (its registry index and its values in the core's
parameter order, ``fl_model_parameter``), the mass, an ``FlModelBasedModelParams`` initializer for
``fl_model_based_init_model`` (the compensator's gains given), the steady curve's constants for
``fl_feedforward_init``, and, where the model has terms, an ``FlTerms`` initializer and the map's values
as a ``static const double[]`` for ``fl_model_based_init_model_terms`` (which reads the map from that
array, the caller's storage, on every step: nothing is copied or allocated). Every constant names its
unit.
"""
from __future__ import annotations

import math
from typing import Dict, Optional

import numpy as np

from .._core import MODEL_KINDS
from .._errors import InputError
from ..models.terms import WithTerms
from .tables import position_map

__all__ = ["ODRIVE_FIRMWARES", "odrive_map", "odrive_index", "flat_values", "c_header"]

#: entries, indexing, unit of each ODrive layout (the module docs).
ODRIVE_FIRMWARES: Dict[str, Dict[str, object]] = {
    "fork-54611550": {"entries": None, "index": "counts", "unit": "A",
                      "source": "gchenfc/ODrive@54611550 Firmware/MotorControl/controller.hpp: float cogging_map[8192]"},
    "mainline": {"entries": 3600, "index": "turns*3600", "unit": "N·m",
                 "source": "ODrive mainline 0.5.x Controller::Anticogging_t: float cogging_map[3600]"},
}


def odrive_index(position_counts, cpr: int, firmware: str) -> np.ndarray:
    """The entry of the map a firmware reads at a position (counts, continuous across turns)."""
    c = np.asarray(position_counts, dtype=float)
    if firmware == "fork-54611550":
        return np.mod(np.floor(c), cpr).astype(int)
    entries = ODRIVE_FIRMWARES["mainline"]["entries"]
    return np.mod(np.floor(c / cpr * entries), entries).astype(int)


def odrive_map(model, *, firmware: str = "fork-54611550", cpr: int = 8192, current_units: bool = False,
               torque_constant: Optional[float] = None) -> Dict[str, object]:
    """The model's position map in ``firmware``'s layout: ``{"values", "unit", "entries", "cpr",
    "firmware", "source", "max_error", "factor"}`` (``factor``: the layout's unit per the model's) (``max_error``: each entry against the map over the span the
    firmware reads it for, both ends included, in the layout's unit)."""
    if firmware not in ODRIVE_FIRMWARES:
        raise InputError(f"invalid firmware = {firmware!r}: expected one of {', '.join(ODRIVE_FIRMWARES)}")
    if not (isinstance(cpr, int) and not isinstance(cpr, bool) and cpr >= 4):
        raise InputError(f"invalid cpr = {cpr!r}: the encoder's counts per revolution, a whole number >= 4")
    pm = position_map(model)
    if pm is None:
        raise InputError("invalid model: it has no position map for an anticogging map (identify it with the "
                         "position-map term)")
    L, P = pm
    m = 2 * math.pi / L
    if abs(m - round(m)) > 1e-6 * m or round(m) < 1:
        raise InputError(f"invalid model: its map's period {L!r} rad does not divide one revolution (2π/{m:.6g}); "
                         f"an anticogging map repeats every turn")
    kt = None if torque_constant is None else float(torque_constant)
    if kt is not None and not (math.isfinite(kt) and kt > 0):
        raise InputError(f"invalid torque_constant = {torque_constant!r}: N·m/A, finite and > 0")
    spec = ODRIVE_FIRMWARES[firmware]
    # the factor from the model's unit to the layout's
    if current_units:
        factor = 1.0 if spec["unit"] == "A" else kt
        if factor is None:
            raise InputError("missing torque_constant: the mainline map holds N·m and the model is in amperes")
    else:
        if kt is None and spec["unit"] == "A":
            raise InputError("missing torque_constant: the model's torque is in N·m and this map holds amperes "
                             "(or say current_units: the model was identified with u = Iq)")
        factor = 1.0 if spec["unit"] == "N·m" else 1.0 / kt
    entries = cpr if spec["entries"] is None else int(spec["entries"])
    centre = (np.arange(entries) + 0.5) * (2 * math.pi / entries)
    values = factor * P(centre)
    # each entry against the map at nine positions across the span it is read over, both ends included
    lo = np.arange(entries)[:, None] + np.linspace(0.0, 1.0, 9)[None, :]
    err = values[:, None] - factor * P(2 * math.pi * lo / entries)
    return {"values": values, "unit": spec["unit"], "entries": entries, "cpr": cpr, "firmware": firmware,
            "source": spec["source"], "max_error": float(np.max(np.abs(err))), "factor": factor}


def flat_values(model) -> list:
    """A model's values in the core's parameter order, as the C ABI's FlModel holds them: a curve as
    its exponential four, a choice as its index, an optional parameter left out as NaN."""
    values = []
    for p in model.parameters():
        v = getattr(model, p.name)
        if p.shape == "per-element":
            values += [float(a) for a in v]
        elif p.shape == "curve":
            if not hasattr(v, "coulomb_n"):
                raise InputError(f"invalid model: the C ABI takes the exponential Stribeck curve, not "
                                 f"{type(v).__name__}")
            values += [v.coulomb_n, v.static_n, v.stribeck_velocity_m_per_s, v.shape]
        elif p.shape == "choice":
            values.append(float(p.choices.index(v)))
        else:
            values.append(float("nan") if v is None else float(v))
    return values


def _c(v: float) -> str:
    if math.isnan(v):
        return "NAN"
    return repr(float(v))


def c_header(plant, *, name: str = "FL_MODEL", kappa: float = 200.0, ki_n_per_m_s: float = 0.0,
             follow: str = "desired") -> str:
    """The C header of the module docs for ``plant`` (a :class:`frictionlab.Plant`)."""
    if not (name.isidentifier() and name.upper() == name):
        raise InputError(f"invalid name = {name!r}: an upper-case C identifier (e.g. FL_STAGE)")
    follows = {"desired": 0, "measured": 1, "both": 2}
    if follow not in follows:
        raise InputError(f"invalid follow = {follow!r}: expected one of {', '.join(follows)}")
    for field, v in (("kappa", kappa), ("ki_n_per_m_s", ki_n_per_m_s)):
        if not (math.isfinite(float(v)) and float(v) >= 0):
            raise InputError(f"invalid {field} = {v!r}: it must be finite and >= 0")
    friction = plant.friction
    core, terms = (friction.model, friction.terms) if isinstance(friction, WithTerms) else (friction, None)
    values = flat_values(core)
    kinds = list(MODEL_KINDS)
    elements = len(getattr(core, "stiffness_n_per_m", [0.0])) if core.kind in ("gms", "maxwell-slip") else 1
    rotary = getattr(plant, "axis", "linear") == "rotary"
    u = {"m": "rad" if rotary else "m", "n": "n_m" if rotary else "n", "kg": "kg_m2" if rotary else "kg"}
    names = [p.name for p in core.parameters()]
    curve, viscous = core.steady_curve()
    lines = [f"/* {name}: a {core.kind} model identified by frictionlab, for the C ABI (frictionlab.h).",
             f" * Axis: {'rotary (rad, N·m, kg·m²: the ABI fields named _m, _n, _kg hold them)' if rotary else 'linear'}.",
             " * Generated: `frictionlab export --format c-header`. Do not edit; regenerate from the parameter file. */",
             f"#ifndef {name}_H", f"#define {name}_H", "", '#include <math.h>', '#include "frictionlab.h"', "",
             f"#define {name}_KIND {kinds.index(core.kind)}u /* fl_model_kind_name: \"{core.kind}\" */",
             f"#define {name}_ELEMENTS {elements}u",
             f"#define {name}_MASS_{u['kg'].upper()} {_c(plant.mass_kg)}",
             f"/* the values in the core's order: {', '.join(names)} */",
             f"#define {name}_VALUES {{ {', '.join(_c(v) for v in values)} }}",
             f"#define {name}_N_VALUES {len(values)}u", "",
             f"/* for fl_model_based_init_model(mem, len, &{name}_MODEL_BASED, sample_s) */",
             f"static const FlModelBasedModelParams {name}_MODEL_BASED = {{",
             f"    .mass_kg = {_c(plant.mass_kg)}, .kappa = {_c(kappa)}, .ki_n_per_m_s = {_c(ki_n_per_m_s)}, "
             f".follow = {follows[follow]}u,",
             f"    .model = {{ .kind = {name}_KIND, .elements = {name}_ELEMENTS, .values = {name}_VALUES }},",
             "};", "",
             "/* the steady curve, for fl_feedforward_init (s(|v|) sgn v + viscous v) */"]
    if hasattr(curve, "coulomb_n"):
        lines += [f"#define {name}_COULOMB_{u['n'].upper()} {_c(curve.coulomb_n)}",
                  f"#define {name}_STATIC_{u['n'].upper()} {_c(curve.static_n)}",
                  f"#define {name}_STRIBECK_VELOCITY_{u['m'].upper()}_PER_S {_c(curve.stribeck_velocity_m_per_s)}",
                  f"#define {name}_SHAPE {_c(curve.shape)}"]
    lines += [f"#define {name}_VISCOUS_{u['n'].upper()}_S_PER_{u['m'].upper()} {_c(viscous)}"]
    t = terms
    if t is not None and not t.is_none():
        table = bool(t.map_table_n)
        values = list(t.map_table_n) if table else list(t.map_cos_n) + list(t.map_sin_n)
        lines += ["", f"/* the terms around the model, for fl_model_based_init_model_terms(mem, len, &{name}_MODEL_BASED,",
                  f" * &{name}_TERMS, {name}_MAP_VALUES, {name}_MAP_LEN, sample_s); the map's values stay in this",
                  " * static array, which the instance reads on every step */",
                  f"#define {name}_HAS_TERMS 1",
                  f"static const FlTerms {name}_TERMS = {{",
                  f"    .offset_n = {_c(t.offset_n)}, .viscous_asymmetry_n_s_per_m = {_c(t.viscous_asymmetry_n_s_per_m)},",
                  f"    .map_period_m = {_c(t.map_period_m)}, .map_kind = {1 if table else 0}u /* "
                  f"{'a periodic table' if table else 'a harmonic series: a_1..a_n then b_1..b_n'} */,",
                  f"    .drift_amplitude = {_c(t.drift_amplitude)}, .drift_time_constant_s = {_c(t.drift_time_constant_s)}, "
                  f".drift_rate_per_s = {_c(t.drift_rate_per_s)},", "};",
                  f"#define {name}_MAP_LEN {len(values)}u",
                  f"#define {name}_MAP_PERIOD_{u['m'].upper()} {_c(t.map_period_m)}"]
        if values:
            lines.append(f"static const double {name}_MAP_VALUES[] = {{ {', '.join(_c(v) for v in values)} }};")
        else:
            lines.append(f"#define {name}_MAP_VALUES NULL")
    lines += ["", f"#endif /* {name}_H */", ""]
    return "\n".join(lines)
