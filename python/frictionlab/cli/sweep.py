"""`frictionlab sweep`: a Monte Carlo sweep of closed-loop runs."""
from __future__ import annotations

from pathlib import Path

from ._common import DaskAndProgress, add_dask_options


def run(args) -> int:
    from ..studies.sweep import run_sweep

    with DaskAndProgress(args, "sweep") as (client, progress):
        results = run_sweep(args.config, args.out, workers=args.workers, chunk=args.chunk, client=client,
                            progress=progress)
    print(f"wrote {results} and {Path(args.out) / 'summary.md'}")
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    w = sub.add_parser("sweep", help="a Monte Carlo sweep of closed-loop runs (plant mismatch, sensing, seeds)",
                       description="Run every run of SWEEP.toml (docs/sweeps.md) and write DIR/results.csv (one row per "
                                   "run: its parameters and metrics), DIR/summary.md and figures. Resumes an "
                                   "interrupted sweep.")
    w.add_argument("--config", required=True, metavar="SWEEP.toml")
    w.add_argument("--out", required=True, metavar="DIR")
    add_dask_options(w)
    w.set_defaults(run=run)
