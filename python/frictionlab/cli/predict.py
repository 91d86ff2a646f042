"""`frictionlab predict`: the force an identified model predicts for a record's motion."""
from __future__ import annotations

from ._common import positive_float


def run(args) -> int:
    from ..emps import load
    from ..identify.inverse import predict_force
    from ..io import load_plant, write_csv

    plant = load_plant(args.params)
    data = load(args.data, force_gain_n_per_v=args.force_gain, require_u=False)
    p = predict_force(plant, data, cutoff_hz=args.cutoff_hz, drop=args.drop, decimation=args.decimation)
    write_csv(args.out, {"t": p.t, "u_pred": p.u_pred, "friction_n": p.friction_n})
    extra = (f"; relerr {p.relerr_percent:.4f}% against the record's u (decimated by {args.decimation})"
             if p.relerr_percent is not None else "")
    print(f"wrote {args.out}: {len(p.t)} rows of t,u_pred,friction_n{extra}")
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    from ._common import whole_number

    p = sub.add_parser("predict", help="the force an identified plant predicts for a record's motion",
                       description="From DATA.csv's t,x (extra columns ignored): x filtered, differentiated and "
                                   "trimmed by the EMPS benchmark's protocol, the model of PARAMS driven by the "
                                   "filtered x, u_pred = m a + F. Writes t,u_pred,friction_n; prints the relative "
                                   "error 100 |u - u_pred| / |u| on the decimated force when DATA has u.")
    p.add_argument("--params", required=True, metavar="PARAMS", help="a parameter file, .toml or .json")
    p.add_argument("--data", required=True, metavar="DATA.csv")
    p.add_argument("--out", required=True, metavar="PRED.csv")
    p.add_argument("--force-gain", type=float, default=None, metavar="N_PER_V",
                   help="DATA's u is in volts: the force is N_PER_V * u")
    p.add_argument("--cutoff-hz", type=positive_float("cutoff-hz"), default=100.0, metavar="HZ")
    p.add_argument("--decimation", type=whole_number("decimation", 1), default=10, metavar="R")
    p.add_argument("--drop", type=whole_number("drop", 0), default=49, metavar="N")
    p.set_defaults(run=run)
