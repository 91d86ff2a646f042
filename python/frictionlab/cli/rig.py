"""`frictionlab rig`: an experiment run on a virtual rig, recorded as a drive records it."""
from __future__ import annotations

from ._common import add_loop_options, loop_parts, positive_float


def run(args) -> int:
    from .. import control as c
    from ..io import load_plant, read_csv_columns, write_csv
    from ..rig import run_rig

    plant = load_plant(args.params)
    ref = read_csv_columns(args.experiment, ["t", "x"])
    ctrl = c.make_controller(args.controller, plant)
    t, xm, u, r = run_rig(plant, ref["t"], ref["x"], controller=ctrl, sample_s=args.sample, **loop_parts(args))
    write_csv(args.out, {"t": t, "x": xm, "u": u})
    if args.truth:
        write_csv(args.truth, {"t": t, "x": r.x, "friction": r.friction})
    print(f"wrote {args.out}: {len(t)} samples of t,x,u (measured position, commanded force); tracking RMS "
          f"{r.rms():.3e} m" + (f"; the true motion and friction in {args.truth}" if args.truth else ""))
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    g = sub.add_parser("rig", help="run an experiment on a virtual rig and record what a drive records",
                       description="A position loop (the paper's PID by default) on the plant of PARAMS tracks REF.csv "
                                   "through the sensing options; writes t,x,u (measured position, commanded force).")
    g.add_argument("--params", required=True, metavar="PARAMS", help="the rig's (hidden) plant, .toml or .json")
    g.add_argument("--experiment", required=True, metavar="REF.csv", help="t,x, as `frictionlab experiment` writes")
    g.add_argument("--out", required=True, metavar="DATA.csv")
    g.add_argument("--controller", choices=["pid", "pd"], default="pid")
    g.add_argument("--sample", type=positive_float("sample"), default=1e-4, metavar="S",
                   help="the loop's sample period (default 1e-4 s)")
    g.add_argument("--seed", type=int, default=0, help="seed of the position noise")
    g.add_argument("--truth", metavar="TRUTH.csv", help="also write the true t,x,friction (to check an identification)")
    add_loop_options(g)
    g.set_defaults(run=run)
