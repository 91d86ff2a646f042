"""`frictionlab rig`: an experiment run on a virtual rig, recorded as a drive records it."""
from __future__ import annotations

from .._errors import InputError
from ._common import add_loop_options, loop_parts, positive_float


def _replay(args) -> int:
    from ..emps import load
    from ..io import load_plant, write_csv
    from ..experiments.replay import replay

    if args.experiment:
        raise InputError("invalid --experiment: --replay runs the record's own loop and reference")
    plant = load_plant(args.params)
    data = load(args.replay, force_gain_n_per_v=args.force_gain)
    r = replay(plant, data)
    write_csv(args.out, r.columns())
    e = r.errors
    print(f"wrote {args.out}: {len(r.t)} samples of the loop replayed; relative errors (from sample {r.drop + 1} "
          f"on): position {e['position']:.4g}%, velocity {e['velocity']:.4g}%, acceleration "
          f"{e['acceleration']:.4g}%, force {e['force']:.4g}%")
    return 0


def run(args) -> int:
    if args.replay:
        return _replay(args)
    if not args.experiment:
        raise InputError("missing --experiment (or --replay DATA.csv)")
    from .. import control as c
    from ..io import load_plant, read_csv_columns, write_csv
    from ..experiments.rig import run_rig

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
                                   "through the sensing options; writes t,x,u (measured position, commanded force). "
                                   "With --replay DATA.csv: the stage's own loop replayed, writes "
                                   "t,x_sim,v_sim,a_sim,u_sim.")
    g.add_argument("--params", required=True, metavar="PARAMS", help="the rig's (hidden) plant, .toml or .json")
    g.add_argument("--experiment", metavar="REF.csv", help="t,x, as `frictionlab experiment` writes")
    g.add_argument("--replay", metavar="DATA.csv",
                   help="instead: replay a stage's record (t,x,u,x_ref) in its own loop, the EMPS benchmark's PD "
                        "(docs/emps.md), on the plant of PARAMS, and print the relative errors")
    g.add_argument("--force-gain", type=float, default=None, metavar="N_PER_V",
                   help="--replay: the record's u is in volts")
    g.add_argument("--out", required=True, metavar="DATA.csv")
    g.add_argument("--controller", choices=["pid", "pd"], default="pid")
    g.add_argument("--sample", type=positive_float("sample"), default=1e-4, metavar="S",
                   help="the loop's sample period (default 1e-4 s)")
    g.add_argument("--seed", type=int, default=0, help="seed of the position noise")
    g.add_argument("--truth", metavar="TRUTH.csv", help="also write the true t,x,friction (to check an identification)")
    add_loop_options(g)
    g.set_defaults(run=run)
