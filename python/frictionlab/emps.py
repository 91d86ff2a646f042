"""The EMPS benchmark: a real positioning stage's measured data and its published reference model.

Janot, Gautier & Brunot, "Data Set and Reference Models of EMPS", 2019 Workshop on Nonlinear System
Identification Benchmarks: a prismatic joint of a machine tool (DC motor, ball screw), its position
measured at 1 kHz under a PD loop. The benchmark's reference model is the inverse dynamic model
identified by least squares (IDIM-LS),

    u = M x'' + F_v x' + F_c sgn(x') + offset,

identified by least squares (IDIM-LS) through a fixed protocol of filtering, differentiation and
decimation. Both are general and live in :mod:`frictionlab.identify` (:mod:`~frictionlab.identify.protocol`,
:mod:`~frictionlab.identify.linear`); this module holds what is the benchmark's own: its record (shipped),
the rig's constants and the published values. Its names that moved are re-exported here.

Examples
--------
>>> import frictionlab as fl
>>> fit = fl.emps.idim_ls(fl.emps.load())
>>> round(fit.parameters["M"], 2), round(fit.relerr_percent, 2)
(95.11, 4.08)
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

from ._errors import InputError
from .identify.linear import IdimFit, idim_ls
from .identify.metrics import relerr
from .identify.protocol import Protocol, diffcent, matlab_decimate, matlab_filtfilt, protocol
from .identify.record import SAMPLING_TOLERANCE, Record, sample_period
from .io.table import read_csv_columns

__all__ = ["RIG", "PUBLISHED", "PUBLISHED_ASYMMETRIC", "DATA_FILE", "EmpsData", "Protocol", "IdimFit", "load",
           "protocol", "idim_ls", "diffcent", "matlab_filtfilt", "matlab_decimate", "relerr", "sample_period"]

DATA_FILE = Path(__file__).parent / "data" / "emps_estimation.csv.gz"

#: The rig's constants (the benchmark's data file): drive gain [N/V], outer position-loop gain [1/s],
#: inner velocity-loop gain [V/(m/s)], the drive's saturation [V].
RIG = {"g_tau_n_per_v": 35.15065188, "k_p_per_s": 160.18, "k_v_v_s_per_m": 243.45, "saturation_v": 10.0}

#: The published IDIM-LS model and its relative error on the estimation set [%].
PUBLISHED = {"M": 95.1089, "F_v": 203.5034, "F_c": 20.3935, "offset": -3.1648, "relerr": 4.0834}
#: The published asymmetric variant.
PUBLISHED_ASYMMETRIC = {"M": 95.1540, "F_v+": 166.7061, "F_c+": 20.1440, "F_v-": 240.4236,
                        "F_c-": 20.6277, "relerr": 3.1117}

#: A record of the stage (the identification's :class:`~frictionlab.identify.record.Record`).
EmpsData = Record
#: The old name of :data:`frictionlab.identify.record.SAMPLING_TOLERANCE`.
STEP_TOLERANCE = SAMPLING_TOLERANCE


def load(path=None, *, force_gain_n_per_v: Optional[float] = None, require_u: bool = True,
         axis: str = "linear") -> EmpsData:
    """The benchmark's estimation set (shipped with frictionlab), or a stage's record with the columns
    ``t,x,u`` (s, m, N) and optionally ``x_ref`` (m), CSV, optionally gzip-compressed. Other columns are
    accepted and ignored. ``force_gain_n_per_v``: ``u`` is in volts, the force is ``gain * u``.
    ``require_u=False``: a record of the motion alone (``t,x``) is accepted too (for a prediction).
    ``axis = "rotary"``: x in rad and u in N·m (or a drive's current)."""
    path = DATA_FILE if path is None else Path(path)
    if force_gain_n_per_v is not None and not (math.isfinite(force_gain_n_per_v) and force_gain_n_per_v > 0):
        raise InputError(f"invalid --force-gain / force_gain_n_per_v = {force_gain_n_per_v!r} N/V: it must be a finite "
                         f"number > 0")
    col = read_csv_columns(path, ["t", "x", "u"] if require_u else ["t", "x"],
                           optional=["x_ref"] if require_u else ["u", "x_ref"], allow_extra=True)
    if len(col["t"]) == 0:
        raise InputError(f"invalid data file {str(path)!r}: no data rows under the header")
    u = col.get("u")
    if u is not None and force_gain_n_per_v is not None:
        u = force_gain_n_per_v * u
    return EmpsData(t=col["t"], x=col["x"], u=u, x_ref=col.get("x_ref"), axis=axis, meta={"path": str(path)})


