"""`frictionlab reproduce`: a paper's figures and tables into a folder."""
from __future__ import annotations

from pathlib import Path



def run(args) -> int:
    from tqdm import tqdm

    from ..paper import emps2019, lugre1995, reproduce

    if args.paper == "emps-2019":
        if args.full:
            raise ValueError("invalid --full: only the nilkhamhang-sano reproduction writes every-sample CSVs")
        lines = emps2019.reproduce(Path(args.out), quick=args.quick)
    elif args.paper == "lugre-1995":
        if args.full:
            raise ValueError("invalid --full: only the nilkhamhang-sano reproduction writes every-sample CSVs")
        lines = lugre1995.reproduce(Path(args.out), quick=args.quick)
    else:
        lines = reproduce(Path(args.out), quick=args.quick, full=args.full)
    for line in lines:
        tqdm.write(line)  # above the progress bar, not through it
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    r = sub.add_parser("reproduce", help="reproduce the paper's Figs. 3-7 and Table I into a folder",
                       description="Figures (PNG + CSV), table1.csv/.md, summary.json and report.md into OUT. "
                                   "--paper lugre-1995: the LuGre benchmark of Canudas de Wit et al. (1995) instead "
                                   "(presliding, hysteresis loops, stick-slip, hunting; figures and summary.json). "
                                   "--paper emps-2019: the EMPS benchmark's measured stage, its published IDIM-LS "
                                   "model reproduced beside every frictionlab model (docs/emps.md).")
    r.add_argument("--out", required=True, metavar="DIR")
    r.add_argument("--paper", choices=["nilkhamhang-sano", "lugre-1995", "emps-2019"], default="nilkhamhang-sano",
                   help="which paper to reproduce (default: Nilkhamhang & Sano's, the GMS compensator)")
    r.add_argument("--quick", action="store_true", help="shortened runs (seconds), for tests")
    r.add_argument("--full", action="store_true",
                   help="fig4.csv and fig5.csv at every controller sample (50 MB) instead of every 50th row (1 MB)")
    r.set_defaults(run=run)
