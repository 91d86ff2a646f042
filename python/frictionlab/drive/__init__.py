"""From an identified model to what a drive loads (``frictionlab export``, ``fl.export``): a friction
table against velocity, a cogging table, an ODrive anticogging map, a C header for the C ABI. The
tables and their readers are :mod:`.tables`, the drives' own layouts :mod:`.layouts`; docs/export.md
walks from a record to a drive."""
from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Dict, Optional, Union

import numpy as np

from .._errors import InputError
from ..io.files import load_plant
from ..io.table import read_csv_columns, read_header, write_csv
from ..models.axis import rotary_name
from ..models.friction import Plant
from .layouts import ODRIVE_FIRMWARES, c_header, flat_values, odrive_index, odrive_map
from .tables import (CoggingTable, VelocityTable, cogging_table, dynamic_parts, interpolate_cogging_table,
                     interpolate_velocity_table, position_map, steady_friction, velocity_table)

__all__ = ["FORMATS", "export", "read_velocity_table", "read_cogging_table", "read_odrive_map", "VelocityTable",
           "CoggingTable", "velocity_table", "cogging_table", "interpolate_velocity_table",
           "interpolate_cogging_table", "steady_friction", "position_map", "odrive_map", "odrive_index",
           "c_header", "flat_values", "ODRIVE_FIRMWARES"]

#: The formats ``export`` writes.
FORMATS = ("velocity-table", "cogging-table", "odrive-anticogging", "c-header")


def _names(plant: Plant, *names: str):
    rot = getattr(plant, "axis", "linear") == "rotary"
    return [rotary_name(n) if rot else n for n in names]


def export(params: Union[str, Path, Plant], format: str, out: Union[str, Path], *, points: Optional[int] = None,
           max_velocity: Optional[float] = None, int8: bool = False, int8_scale: Optional[float] = None,
           firmware: str = "fork-54611550", cpr: int = 8192, current_units: bool = False,
           torque_constant: Optional[float] = None, odrive_axis: str = "axis0", name: str = "FL_MODEL",
           kappa: float = 200.0, ki_n_per_m_s: float = 0.0, follow: str = "desired",
           plot: Optional[Union[str, Path]] = None) -> Dict[str, object]:
    """Write ``params`` (a parameter file or a Plant) as ``format`` to ``out`` (and, for the tables, a
    metadata file ``<out>.json`` beside it: the model, the units, the stated error). Returns the
    report: ``{"format", "files", "summary", "warnings", ...the format's figures}``. A dynamic model as
    a table warns (``UserWarning``) what the table drops. ``plot``: a figure of the table (read back as
    the drive interpolates it) against the model's curve or map, and their difference."""
    if format not in FORMATS:
        raise InputError(f"invalid format = {format!r}: expected one of {', '.join(FORMATS)}")
    plant = params if isinstance(params, Plant) else load_plant(params)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    model = plant.friction
    notes = []
    if format in ("velocity-table", "cogging-table") and dynamic_parts(model):
        notes.append(f"a table of the {model.kind} model drops {dynamic_parts(model)}")
        warnings.warn(notes[-1], stacklevel=2)
    report: Dict[str, object] = {"format": format, "files": [str(out)], "warnings": notes}
    meta_path = _meta_path(out)
    if format == "velocity-table":
        if points is None or max_velocity is None:
            raise InputError("missing points or max_velocity: a velocity table needs its breakpoints per side and "
                             "the largest speed (--points N --max-velocity V)")
        tab = velocity_table(model, int(points) if isinstance(points, (int, np.integer)) else points, max_velocity)
        cd, cv, cf = _names(plant, "direction", "velocity_m_per_s", "friction_n")
        write_csv(out, {cd: tab.direction, cv: tab.velocity, cf: tab.friction})
        report.update(max_deviation=tab.max_deviation, at_velocity=tab.at_velocity, points=int(points))
        report["summary"] = (f"{points} breakpoints a side up to {max_velocity:g}: the drive's interpolation deviates "
                             f"from the model's steady curve by at most {tab.max_deviation:.4g} (at {tab.at_velocity:.4g})")
        meta = {"format": format, "points_per_side": int(points), "max_velocity": float(max_velocity),
                "max_deviation": tab.max_deviation, "at_velocity": tab.at_velocity,
                "interpolation": "linear within a side (v < 0, v >= 0), the end value held beyond the last breakpoint",
                "excludes": "the position map and the drift; a dynamic model's presliding and memory"}
    elif format == "cogging-table":
        if points is None:
            raise InputError("missing points: a cogging table needs its size K (--points K)")
        tab = cogging_table(model, points, int8=int8, scale=int8_scale)
        cx, cm = _names(plant, "position_m", "map_n")
        x = np.arange(points) * tab.period / points
        col = "value_int8" if tab.scale is not None else cm
        write_csv(out, {"index": np.arange(points), cx: x, col: tab.values})
        report.update(max_error=tab.max_error, rms_error=tab.rms_error, amplitude=tab.amplitude, scale=tab.scale)
        report["summary"] = (f"{points} points over the period {tab.period:.6g}" +
                             (f", int8 with scale {tab.scale:.6g}" if tab.scale is not None else "") +
                             f": against the map (amplitude {tab.amplitude:.4g}) the table's periodic interpolation "
                             f"differs by at most {tab.max_error:.4g} (RMS {tab.rms_error:.4g})")
        meta = {"format": format, "points": int(points), "period": tab.period, "scale": tab.scale,
                "unit": _names(plant, "force_n")[0], "max_error": tab.max_error, "rms_error": tab.rms_error,
                "amplitude": tab.amplitude, "interpolation": "periodic linear between the K points"}
    elif format == "odrive-anticogging":
        mp = odrive_map(model, firmware=firmware, cpr=cpr, current_units=current_units,
                        torque_constant=torque_constant)
        col = "iq_a" if mp["unit"] == "A" else "torque_n_m"
        write_csv(out, {"index": np.arange(mp["entries"]), col: mp["values"]})
        meta = {"format": format, "firmware": firmware, "source": mp["source"], "entries": mp["entries"],
                "cpr": cpr, "unit": mp["unit"], "factor": mp["factor"], "max_error": mp["max_error"],
                "indexing": ("entry = floor(position_counts) mod cpr" if firmware == "fork-54611550" else
                             "entry = floor(position_turns * 3600) mod 3600")}
        if firmware == "fork-54611550":
            loader = out.with_name(out.stem + ".odrivetool.py")
            loader.write_text(_odrivetool(mp["values"], odrive_axis, out.name))
            report["files"].append(str(loader))
        else:
            arr = out.with_name(out.stem + ".h")
            arr.write_text("/* the anticogging map for ODrive mainline 0.5.x (float cogging_map[3600], N·m, entry = "
                           "floor(turns * 3600) mod 3600), by frictionlab export */\nstatic const float "
                           "FL_COGGING_MAP[3600] = {\n" + ",\n".join(f"    {float(v)!r}f" for v in mp["values"]) + "\n};\n")
            report["files"].append(str(arr))
        report.update(max_error=mp["max_error"], unit=mp["unit"], entries=mp["entries"])
        report["summary"] = (f"{mp['entries']} entries in {mp['unit']} for {firmware} ({mp['source']}); against the "
                             f"map at every count the entries differ by at most {mp['max_error']:.4g} {mp['unit']}")
    else:
        text = c_header(plant, name=name, kappa=kappa, ki_n_per_m_s=ki_n_per_m_s, follow=follow)
        out.write_text(text)
        report["summary"] = f"{name}: the {model.kind} model, its mass and the compensator's gains as a C header"
        return report
    meta["model"] = model.kind
    meta_path.write_text(json.dumps(meta, indent=2) + "\n")
    report["files"].append(str(meta_path))
    if plot is not None:
        _plot(plant, format, out, plot, meta)
        report["files"].append(str(plot))
    return report


def _plot(plant: Plant, format: str, out: Path, path, meta: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..models.axis import UNITS

    u = UNITS[getattr(plant, "axis", "linear")]
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    if format == "velocity-table":
        d, v, f, _ = read_velocity_table(out)
        vmax = float(meta["max_velocity"])
        s = np.concatenate([np.geomspace(vmax * 1e-6, vmax, 2000), np.linspace(0, vmax, 2001)[1:]])
        grid = np.sort(np.concatenate([-s, s]))
        curve = steady_friction(plant.friction, grid)
        table = interpolate_velocity_table(d, v, f, grid)
        ax[0].plot(grid, curve, color="k", lw=1.2, label="the model's steady friction")
        ax[0].plot(grid, table, lw=0.9, label=f"the table, interpolated ({meta['points_per_side']} a side)")
        ax[0].plot(v, f, "o", ms=4, label="breakpoints")
        ax[1].plot(grid, table - curve, lw=0.9)
        ax[1].set(xlabel=f"velocity [{u.velocity}]", ylabel=f"table - model [{u.force}]",
                  title=f"largest deviation {meta['max_deviation']:.4g} {u.force}")
        ax[0].set(ylabel=f"friction [{u.force}]")
    else:
        L, P = position_map(plant.friction)
        x = np.linspace(0, L, 4000)
        if format == "cogging-table":
            period, values, scale, _ = read_cogging_table(out)
            table = interpolate_cogging_table(period, values, x, scale=scale)
            label, unit, factor = f"the table, interpolated (K = {meta['points']})", u.force, 1.0
        else:
            values, _ = read_odrive_map(out)
            table = values[odrive_index(x / (2 * np.pi) * meta["cpr"], meta["cpr"], meta["firmware"])]
            label = f"the map as {meta['firmware']} reads it ({meta['entries']} entries)"
            unit, factor = meta["unit"], float(meta["factor"])
        ax[0].plot(x, factor * P(x), color="k", lw=1.2, label="the model's position map")
        ax[0].plot(x, table, lw=0.9, label=label)
        ax[1].plot(x, table - factor * P(x), lw=0.9)
        ax[0].set(ylabel=f"map [{unit}]")
        ax[1].set(xlabel=f"position over the period [{u.position}]", ylabel=f"table - map [{unit}]",
                  title=f"largest difference {meta['max_error']:.4g} {unit}")
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _odrivetool(values, axis: str, csv_name: str) -> str:
    body = ",\n".join(f"    {float(v)!r}" for v in values)
    return (f"# The anticogging map from frictionlab export ({csv_name}), for the ODrive firmware gchenfc/ODrive@54611550\n"
            "# (float cogging_map[8192], amperes of Iq indexed by the position in counts mod the CPR).\n"
            "# Run inside odrivetool (where odrv0 is connected), e.g. `%run -i this_file.py`.\n"
            f"MAP = [\n{body}\n]\n"
            "for i, v in enumerate(MAP):\n"
            f"    odrv0.{axis}.controller.write_anticogging_map(i, v)\n")


def _meta_path(path) -> Path:
    """Where a table's metadata lies: ``<table>.json`` beside it."""
    path = Path(path)
    return path.with_name(path.name + ".json")


def _read(path):
    """A table as written: its columns in the file's order, and its metadata."""
    p = _meta_path(path)
    if not p.exists():
        raise InputError(f"invalid table {path}: its metadata file {p.name} is missing beside it")
    cols = read_csv_columns(path, read_header(path))
    return list(cols.values()), json.loads(p.read_text())


def read_velocity_table(path):
    """A velocity table as written: ``(direction, velocity, friction, metadata)``."""
    (d, v, f, *_), meta = _read(path)
    return d, v, f, meta


def read_cogging_table(path):
    """A cogging table as written: ``(period, values, scale, metadata)`` (values times scale is the map)."""
    cols, meta = _read(path)
    return float(meta["period"]), cols[2], meta["scale"], meta


def read_odrive_map(path):
    """An ODrive map as written: ``(values, metadata)``."""
    cols, meta = _read(path)
    return cols[1], meta
