"""`frictionlab compare-models`: every model fitted and ranked on held-out data."""
from __future__ import annotations

from pathlib import Path
from typing import List

from .._errors import InputError
from ._common import parse_bounds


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


def _run_record(args) -> int:
    import sys

    from ..emps import load
    from ..identify.compare import compare_on_record, write_comparison

    if args.heldout:
        raise InputError("invalid --heldout: a rig's t,x,u record is split by --train-fraction")
    records = [load(path, force_gain_n_per_v=args.force_gain, axis=args.axis) for path in args.data]
    data = records[0] if len(records) == 1 else records
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    terms = args.terms or "viscous,asymmetry,position-map"
    counts = _counts(args.blocks or "1-4")
    from ..models.friction import MODELS

    bar = None
    if sys.stderr.isatty():
        from tqdm import tqdm

        if any(m not in MODELS for m in models):
            raise InputError(f"invalid --models: {', '.join(m for m in models if m not in MODELS)}; expected names of "
                             f"{', '.join(MODELS)}")
        fits = sum(len(counts) if MODELS[m].ELEMENTS else 1 for m in models) * (1 + args.folds)
        bar = tqdm(total=fits, desc="compare-models", unit="fit", leave=False)

    def note(label):
        bar.set_postfix_str(label)
        bar.update()

    table, fitted, held, selection = compare_on_record(data, models=models, blocks=counts,
                                                       terms=[s for s in terms.split(",") if s.strip()],
                                                       train_fraction=args.train_fraction, folds=args.folds,
                                                       bounds=parse_bounds(args.bound, args.axis),
                                                       reduce=not args.no_reduce, progress=note if bar is not None else None)
    if bar is not None:
        bar.close()
    write_comparison(args.out, table, fitted, held, selection, args.train_fraction)
    shown = table.drop(columns=["terms", "cv_folds", "flags", "held_at_bound", "held", "reduced_to", "nrms_fit",
                                "nrms_heldout"])
    print(shown.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    if selection is not None:
        print(f"recommended: {selection['model']} (by {selection['criterion']}: {selection['rule']}; runner-up "
              f"{selection['runner_up']})")
        for r in table.itertuples():
            if r.flags:
                print(f"flagged {r.model}: {r.flags}" + (f"; reduced to {r.reduced_to}" if r.reduced_to else ""))
            if r.held:
                print(f"{r.model} holds {r.held}")
    out = Path(args.out)
    print(f"wrote {out / 'models.csv'}, {out / 'models.md'}, {out / 'heldout.png'} and {len(fitted)} parameter files "
          f"in {out / 'params'}")
    return 0


def run(args) -> int:
    from ..identify.motion import read_motion_csv
    from ..identify.selection import compare_models
    from ._common import csv_header

    header = csv_header(args.data[0])
    if "u" in header and "friction" not in header:
        return _run_record(args)
    if len(args.data) > 1:
        raise InputError("invalid --data: several records are a rig's t,x,u records; t,x,friction data are one file")
    args.data = args.data[0]
    if not args.heldout:
        raise InputError("missing --heldout: t,x,friction data are scored on a second file")
    train, held = read_motion_csv(args.data), read_motion_csv(args.heldout)
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    table = compare_models(train, held, blocks=_counts(args.blocks or "1-6"), models=models, smooth_s=args.smooth,
                           out=args.out)
    out = Path(args.out)
    print(table.drop(columns="fitted").to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print(f"wrote {out / 'models.csv'}, {out / 'models.md'}, {out / 'heldout.png'}, one figure per model in "
          f"{out / 'heldout'} and {len(table)} parameter files in {out / 'params'}")
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    from ..io.files import KNOWN_MODELS

    c = sub.add_parser("compare-models", help="fit every friction model and rank them on held-out data",
                       description="Fit GMS and Maxwell-slip (once per element count), LuGre, Dahl, the "
                                   "elasto-plastic and the static model to TRAIN.csv (t,x,friction) by least squares; rank them by "
                                   "their NRMS force error on VAL.csv. Writes DIR/models.csv, models.md, heldout.png "
                                   "(and heldout/MODEL.png for each) and each fitted model's parameter file in "
                                   "DIR/params/.")
    c.add_argument("--data", required=True, metavar="TRAIN.csv", action="append",
                   help="t,x,friction; or a rig's record t,x,u[,x_ref] (then every model is fitted by the EMPS "
                        "protocol beside the benchmark's IDIM-LS baselines, split by --train-fraction)")
    c.add_argument("--heldout", metavar="VAL.csv", help="t,x,friction data: the held-out set (required for those)")
    c.add_argument("--out", required=True, metavar="DIR")
    c.add_argument("--blocks", default=None, metavar="N-M",
                   help="element counts for GMS and Maxwell-slip, a range 'N-M' or a list 'N,M,...' (default 1-6; "
                        "1-4 on a t,x,u record)")
    c.add_argument("--models", default=",".join(KNOWN_MODELS), metavar="LIST",
                   help=f"which models, comma-separated (default: all, {','.join(KNOWN_MODELS)})")
    c.add_argument("--smooth", type=float, default=0.01, metavar="S",
                   help="drive the models with x smoothed over S seconds (default 0.01; 0 disables)")
    r = c.add_argument_group("a rig's t,x,u record")
    r.add_argument("--train-fraction", type=float, default=0.8, metavar="F",
                   help="fit on t < t0 + F (t_end - t0), score the rest (default 0.8)")
    r.add_argument("--axis", choices=["linear", "rotary"], default="linear",
                   help="rotary: x in rad, u in N·m (or the drive's current); the reports and files in rotary units")
    r.add_argument("--bound", action="append", metavar="NAME=LOW:HIGH",
                   help="override the search's box of a positive model parameter, for every model that has it")
    r.add_argument("--folds", type=int, default=5, metavar="K",
                   help="blocked cross-validation over K contiguous segments (default 5; 0: none, the held-out block "
                        "ranks); the recommendation is the simplest model within one standard error of the best")
    r.add_argument("--no-reduce", action="store_true",
                   help="leave a flagged model out of the recommendation without refitting it reduced (by default "
                        "it is refitted without the freedom its flags name: a block removed, a parameter held)")
    r.add_argument("--terms", default=None, metavar="LIST",
                   help="the terms every model gets (default viscous,asymmetry,position-map)")
    r.add_argument("--force-gain", type=float, default=None, metavar="N_PER_V", help="u is in volts")
    c.set_defaults(run=run)
