"""`frictionlab fmu`: a friction model as an FMI 2.0 co-simulation FMU (docs/fmi.md)."""
from __future__ import annotations

from ._common import positive_float


def run(args) -> int:
    from ..io.fmu import export_fmu

    path = export_fmu(params=args.params, kind=args.kind, out=args.out, step_s=args.step)
    print(f"wrote {path} (FMI 2.0 co-simulation, {args.kind}; check it with `fmpy validate {path}`)")
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    f = sub.add_parser("fmu", help="export a friction model as an FMI 2.0 co-simulation FMU",
                       description="Write NAME.fmu: the plant (the mass under the model's friction, input u [N]) or "
                                   "the friction element alone (input v [m/s]), every model parameter an FMU "
                                   "parameter with its unit and the file's value; docs/fmi.md.")
    f.add_argument("--params", metavar="P", help="the model, .toml or .json (default: the paper's plant)")
    f.add_argument("--kind", choices=["plant", "friction"], default="plant")
    f.add_argument("--step", type=positive_float("step"), default=1e-4, metavar="S",
                   help="plant: the integrator's largest step inside a communication step (default 1e-4 s)")
    f.add_argument("--out", required=True, metavar="NAME.fmu")
    f.set_defaults(run=run)
