"""`frictionlab predict`: the force an identified model predicts for a record's motion."""
from __future__ import annotations

import numpy as np

from ._common import positive_float


def run(args) -> int:
    from ..emps import load
    from ..identify.prediction import predict_force
    from ..io import load_plant, write_csv

    plant = load_plant(args.params)
    band = prediction_band(args.params)
    data = load(args.data, force_gain_n_per_v=args.force_gain, require_u=False)
    p = predict_force(plant, data, band=band, cutoff_hz=args.cutoff_hz, drop=args.drop, decimation=args.decimation)
    n, k = len(data.t), p.first_row

    def full(col):
        out = np.full(n, np.nan)
        out[k:] = col
        return out

    cols = {"t": data.t, "u_pred": full(p.u_pred), "friction_n": full(p.friction_n)}
    if p.u_lo is not None:
        cols.update(u_lo=full(p.u_lo), u_hi=full(p.u_hi))
    write_csv(args.out, cols, nan_as_empty=True)
    extra = (f"; relerr {p.relerr_percent:.4f}% against the record's u (decimated by {args.decimation})"
             if p.relerr_percent is not None else "")
    print(f"wrote {args.out}: {n} rows of {','.join(cols)} (the first {k}, before the protocol's warm-up, empty)"
          + ("" if band else "; no prediction band: the parameter file has no fit record with one") + extra)
    return 0


def prediction_band(path):
    """The ``fit.prediction_band`` of a JSON parameter file that has one (``identify`` writes it), else None."""
    import json
    from pathlib import Path

    if Path(path).suffix.lower() != ".json":
        return None
    try:
        d = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None  # load_plant has named what is wrong with the file
    fit = d.get("fit") if isinstance(d, dict) else None
    if not isinstance(fit, dict) or "prediction_band" not in fit:
        return None
    from ..models.axis import linear_name, linear_names

    axis = d.get("axis", "linear")
    band = linear_names({"band": fit["prediction_band"]}, axis, str(path))["band"]
    if axis == "rotary" and isinstance(band.get("linear"), list):
        band["linear"] = [linear_name(str(n), str(path)) for n in band["linear"]]
    return band


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    from ._common import whole_number

    p = sub.add_parser("predict", help="the force an identified plant predicts for a record's motion",
                       description="From DATA.csv's t,x (extra columns ignored): x filtered, differentiated and "
                                   "trimmed by the EMPS benchmark's protocol, the model of PARAMS driven by the "
                                   "filtered x, u_pred = m a + F. Writes t,u_pred,friction_n, one row per row of "
                                   "DATA (the first DROP rows, before the protocol's warm-up, empty), and "
                                   "u_lo,u_hi, the 95%% prediction band of the measured force, when PARAMS is a "
                                   "fit's JSON (identify writes one); prints the relative error "
                                   "100 |u - u_pred| / |u| on the decimated force when DATA has u.")
    p.add_argument("--params", required=True, metavar="PARAMS", help="a parameter file, .toml or .json")
    p.add_argument("--data", required=True, metavar="DATA.csv")
    p.add_argument("--out", required=True, metavar="PRED.csv")
    p.add_argument("--force-gain", type=float, default=None, metavar="N_PER_V",
                   help="DATA's u is in volts: the force is N_PER_V * u")
    p.add_argument("--cutoff-hz", type=positive_float("cutoff-hz"), default=100.0, metavar="HZ")
    p.add_argument("--decimation", type=whole_number("decimation", 1), default=10, metavar="R")
    p.add_argument("--drop", type=whole_number("drop", 0), default=49, metavar="N")
    p.set_defaults(run=run)
