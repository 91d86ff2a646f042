"""`frictionlab compare-models`: every model fitted and ranked on held-out data."""
from __future__ import annotations

from pathlib import Path
from typing import List

from .._errors import InputError


def _counts(text: str) -> List[int]:
    try:
        if "-" in text:
            lo, hi = (int(v) for v in text.split("-", 1))
            counts = list(range(lo, hi + 1))
        else:
            counts = [int(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"invalid --blocks {text!r}: expected a range 'N-M' or a list 'N,M,...' of integers") from None
    return counts  # compare_models checks the counts themselves


def run(args) -> int:
    from ..identify import read_motion_csv
    from ..model_selection import compare_models

    train, held = read_motion_csv(args.data), read_motion_csv(args.heldout)
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    table = compare_models(train, held, blocks=_counts(args.blocks), models=models, smooth_s=args.smooth,
                           out=args.out)
    out = Path(args.out)
    print(table.drop(columns="fitted").to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print(f"wrote {out / 'models.csv'}, {out / 'models.md'}, {out / 'heldout.png'}, one figure per model in "
          f"{out / 'heldout'} and {len(table)} parameter files in {out / 'params'}")
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    from ..io import KNOWN_MODELS

    c = sub.add_parser("compare-models", help="fit every friction model and rank them on held-out data",
                       description="Fit GMS and Maxwell-slip (once per element count), LuGre, Dahl, the "
                                   "elasto-plastic and the static model to TRAIN.csv (t,x,friction) by least squares; rank them by "
                                   "their NRMS force error on VAL.csv. Writes DIR/models.csv, models.md, heldout.png "
                                   "(and heldout/MODEL.png for each) and each fitted model's parameter file in "
                                   "DIR/params/.")
    c.add_argument("--data", required=True, metavar="TRAIN.csv")
    c.add_argument("--heldout", required=True, metavar="VAL.csv")
    c.add_argument("--out", required=True, metavar="DIR")
    c.add_argument("--blocks", default="1-6", metavar="N-M",
                   help="element counts for GMS and Maxwell-slip, a range 'N-M' or a list 'N,M,...' (default 1-6)")
    c.add_argument("--models", default=",".join(KNOWN_MODELS), metavar="LIST",
                   help=f"which models, comma-separated (default: all, {','.join(KNOWN_MODELS)})")
    c.add_argument("--smooth", type=float, default=0.01, metavar="S",
                   help="drive the models with x smoothed over S seconds (default 0.01; 0 disables)")
    c.set_defaults(run=run)
