"""`frictionlab export`: an identified model in the forms drives accept (docs/export.md)."""
from __future__ import annotations

from ._common import positive_float, whole_number


def run(args) -> int:
    from ..drive import export

    report = export(args.params, args.format, args.out, points=args.points, max_velocity=args.max_velocity,
                    int8=args.int8, int8_scale=args.int8_scale, firmware=args.firmware, cpr=args.cpr,
                    current_units=args.current_units, torque_constant=args.torque_constant,
                    odrive_axis=args.odrive_axis, name=args.name, kappa=args.kappa, ki_n_per_m_s=args.ki,
                    follow=args.follow, plot=args.plot)
    print(f"wrote {', '.join(report['files'])}: {report['summary']}")
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    from ..drive import FORMATS, ODRIVE_FIRMWARES

    e = sub.add_parser("export", help="write an identified model as a drive's table, an ODrive map or a C header",
                       description="velocity-table: N breakpoints a side of the steady friction against velocity, "
                                   "placed for the least largest deviation (printed); cogging-table: K points of the "
                                   "position map over its period (--int8 or --int8-scale for an integer table); "
                                   "odrive-anticogging: the map in an ODrive firmware's layout and units, with the "
                                   "odrivetool lines that load it; c-header: the model and the compensator's "
                                   "configuration for the C ABI's init functions. docs/export.md.")
    e.add_argument("--params", required=True, metavar="P", help="the parameter file (.toml or .json)")
    e.add_argument("--format", required=True, choices=FORMATS)
    e.add_argument("--out", required=True, metavar="FILE")
    e.add_argument("--plot", metavar="FIG.png", help="the tables: a figure of the table against the model's curve or map")
    t = e.add_argument_group("tables")
    t.add_argument("--points", type=whole_number("points", 2), metavar="N",
                   help="velocity-table: breakpoints on each side; cogging-table: the table's size K (>= 3)")
    t.add_argument("--max-velocity", type=positive_float("max-velocity"), metavar="V",
                   help="velocity-table: the largest speed the table covers (the model's velocity unit)")
    t.add_argument("--int8", action="store_true", help="cogging-table: int8 values, the scale the largest |P| / 127")
    t.add_argument("--int8-scale", type=positive_float("int8-scale"), metavar="S",
                   help="cogging-table: int8 values of P / S (an error if that clips)")
    o = e.add_argument_group("odrive-anticogging")
    o.add_argument("--firmware", choices=list(ODRIVE_FIRMWARES), default="fork-54611550",
                   help="the layout: fork-54611550 (8192 entries of A by count) or mainline (3600 of N·m by turn)")
    o.add_argument("--cpr", type=whole_number("cpr", 4), default=8192, metavar="N", help="counts per revolution")
    o.add_argument("--current-units", action="store_true",
                   help="the model's torque is the drive's current (identified with u = Iq)")
    o.add_argument("--torque-constant", type=positive_float("torque-constant"), metavar="KT",
                   help="N·m/A, to convert between the model's unit and the layout's")
    o.add_argument("--odrive-axis", default="axis0", metavar="AXIS", help="the axis the odrivetool lines write")
    c = e.add_argument_group("c-header")
    c.add_argument("--name", default="FL_MODEL", metavar="NAME", help="the constants' prefix (upper case)")
    c.add_argument("--kappa", type=float, default=200.0, help="the model-based compensator's kappa (default 200)")
    c.add_argument("--ki", type=float, default=0.0, help="its integral gain (default 0)")
    c.add_argument("--follow", choices=["desired", "measured", "both"], default="desired")
    e.set_defaults(run=run)
