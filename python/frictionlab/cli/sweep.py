"""`frictionlab sweep`: a Monte Carlo sweep of closed-loop runs."""
from __future__ import annotations

import sys
from pathlib import Path

from .._errors import InputError
from ._common import whole_number


def run(args) -> int:
    from ..sweep import run_sweep

    bar = None
    if sys.stderr.isatty():
        from tqdm import tqdm
        bar = tqdm(total=0, desc="sweep", unit="run", leave=False)

    def progress(done, total):
        if bar is not None:
            bar.total = total
            bar.n = done
            bar.refresh()

    client = cluster = None
    try:
        if args.scheduler or args.dask_local:
            try:
                from distributed import Client, LocalCluster
            except ImportError:
                raise InputError("the Dask path needs dask.distributed: pip install 'dask[distributed]'") from None
            if args.scheduler:
                try:
                    client = Client(args.scheduler, timeout="5s")
                except (OSError, TimeoutError) as e:
                    raise InputError(f"cannot reach the Dask scheduler at {args.scheduler!r} within 5 s: {e}") from None
            else:
                cluster = LocalCluster(n_workers=args.dask_local, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None)
                client = Client(cluster)
        results = run_sweep(args.config, args.out, workers=args.workers, chunk=args.chunk, client=client,
                            progress=progress)
    finally:
        if bar is not None:
            bar.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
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
    w.add_argument("--workers", type=whole_number("workers", 0), default=0, metavar="N",
                   help="threads of each local batch (default 0: one per core)")
    w.add_argument("--chunk", type=whole_number("chunk", 1), default=16, metavar="N",
                   help="runs per batch call, or per Dask task (default 16)")
    where = w.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="run the chunks on a Dask cluster (tcp://host:port)")
    where.add_argument("--dask-local", type=whole_number("dask-local", 1), metavar="N",
                       help="start a Dask LocalCluster of N worker processes on this machine and use it")
    w.set_defaults(run=run)
