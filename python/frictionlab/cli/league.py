"""`frictionlab league`: which compensator to ship (compensators × scenarios × references × sensing)."""
from __future__ import annotations

from pathlib import Path

from ._common import DaskAndProgress, add_dask_options


def run(args) -> int:
    from ..studies.league import run_league

    with DaskAndProgress(args, "league") as (client, progress):
        results = run_league(args.config, args.out, workers=args.workers, chunk=args.chunk, client=client,
                             progress=progress)
    out = Path(args.out)
    print(f"wrote {results}, {out / 'league.md'} and {out / 'heatmap.png'}")
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    w = sub.add_parser("league", help="the compensators against each other: scenarios x references x sensing",
                       description="Run the league of LEAGUE.toml (docs/league.md): every compensator, tuned by its "
                                   "rule and fed by an identification of the nominal plant, on every scenario, "
                                   "reference and sensing case. Writes DIR/results.csv, DIR/league.md and "
                                   "DIR/heatmap.png.")
    w.add_argument("--config", required=True, metavar="LEAGUE.toml")
    w.add_argument("--out", required=True, metavar="DIR")
    add_dask_options(w)
    w.set_defaults(run=run)
