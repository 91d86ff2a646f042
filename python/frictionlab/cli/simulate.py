"""`frictionlab simulate`: a force profile applied to the plant."""
from __future__ import annotations

from ._common import positive_float, save_plot


def run(args) -> int:
    from ..io.files import load_plant, read_force_csv
    from ..models.friction import Plant
    from ..simulate.open_loop import ForceProfile, simulate

    plant = load_plant(args.params) if args.params else Plant.paper()
    t, u = read_force_csv(args.force)
    result = simulate(plant, ForceProfile(t, u), dt_s=args.dt)
    result.to_csv(args.out)
    if args.plot:
        save_plot(result, args.plot)
    print(f"wrote {args.out}: {len(result.time)} rows, {int(result.breakaway_counts.sum() + result.stick_counts.sum())} "
          f"switches, {result.steps} steps of at most {args.dt:g} s")
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    from ..simulate.open_loop import DEFAULT_DT_S

    s = sub.add_parser("simulate", help="apply a force profile to the plant and record the response",
                       description="Apply FORCE.csv (header t,u; u held from its row's time to the next; the run ends "
                                   "at the last t) to the plant and write the state at every row to OUT.csv.")
    s.add_argument("--force", required=True, metavar="FORCE.csv")
    s.add_argument("--out", required=True, metavar="OUT.csv")
    s.add_argument("--params", metavar="PARAMS", help="plant parameters, .toml or .json (default: the paper's plant)")
    s.add_argument("--dt", type=positive_float("dt"), default=DEFAULT_DT_S, metavar="SECONDS",
                   help=f"largest integration step (default {DEFAULT_DT_S:g} s)")
    s.add_argument("--plot", metavar="FIG.png", help="also save a figure of the run")
    s.set_defaults(run=run)
