"""`frictionlab demo`: a demonstration run of the paper's plant."""
from __future__ import annotations

from pathlib import Path



def run(args) -> int:
    from ..experiments.demo import run_demo

    for line in run_demo(Path(args.out)):
        print(line)
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    d = sub.add_parser("demo", help="a demonstration run of the paper's plant, with figures")
    d.add_argument("--out", default="results", metavar="DIR")
    d.set_defaults(run=run)
