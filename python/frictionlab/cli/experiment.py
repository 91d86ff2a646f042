"""`frictionlab experiment`: an experiment's reference trajectory for a stage."""
from __future__ import annotations

from ._common import positive_float


def run(args) -> int:
    from ..io import write_csv
    from ..experiments.rig import describe, experiment

    t, x = experiment(args.kind, sample_s=args.sample, duration_s=args.duration)
    write_csv(args.out, {"t": t, "x": x})
    print(f"wrote {args.out}: {len(t)} samples over {t[-1]:g} s, travel {x.min():.3g} to {x.max():.3g} m")
    print(describe(args.kind))
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    e = sub.add_parser("experiment", help="write an experiment's reference trajectory to run on a stage",
                       description="Write REF.csv (t,x) for your position loop to track, and say how to record it.")
    e.add_argument("--kind", required=True, choices=["stribeck", "presliding", "identification"])
    e.add_argument("--out", required=True, metavar="REF.csv")
    e.add_argument("--sample", type=positive_float("sample"), default=1e-4, metavar="S",
                   help="sample period of the reference (default 1e-4 s)")
    e.add_argument("--duration", type=positive_float("duration"), metavar="S",
                   help="identification only: its length (default 4 s)")
    e.set_defaults(run=run)
