"""`frictionlab identify`: a friction model fitted to measured motion and force (t,x,friction or a rig's t,x,u)."""
from __future__ import annotations

import sys

from .._errors import InputError
from ._common import csv_header, parse_bounds, parse_holds, positive_float, whole_number


def run(args) -> int:
    from ..identify.motion import identify_gms, read_motion_csv
    from ..identify.selection import identify_model

    several = len(args.data) > 1
    header = csv_header(args.data[0])
    if args.blocks is None and args.model in ("gms", "maxwell-slip"):
        raise InputError(f"missing --blocks: the {args.model} model needs its number of elements")
    if "u" in header and "friction" not in header:
        if args.inverse == "kernel":
            if several:
                raise InputError("invalid --data: --inverse kernel fits one record; the protocol (the default) fits "
                                 "several")
            args.data = args.data[0]
            if args.model != "gms":
                raise InputError(f"invalid --model {args.model}: --inverse kernel fits GMS only; the default "
                                 f"(--inverse protocol) fits every model")
            return _identify_rig(args)
        return _identify_inverse(args)
    if several:
        raise InputError("invalid --data: several records are a rig's t,x,u records (the protocol); t,x,friction "
                         "data are one file")
    args.data = args.data[0]
    for name in ("terms", "force_gain", "train_fraction"):
        if getattr(args, name) is not None:
            raise InputError(f"invalid --{name.replace('_', '-')}: it applies to a rig's t,x,u record, and "
                             f"{args.data} is t,x,friction")
    if "friction" not in header:
        raise InputError(f"invalid {args.data}: the header {','.join(header)!r} is neither t,x,friction (a measured "
                         f"friction force) nor t,x,u (a rig's commanded force)")
    t, x, f = read_motion_csv(args.data)
    held = read_motion_csv(args.heldout) if args.heldout else None
    smooth = 0.01 if args.smooth is None else args.smooth
    if args.model == "gms":
        r = identify_gms(t, x, f, blocks=args.blocks, method=args.method, seed=args.seed, heldout=held,
                         smooth_s=smooth, progress=sys.stderr.isatty())
    else:
        if args.method != "lsq":
            raise InputError(f"invalid --method {args.method}: {args.model} is fitted by least squares only (lsq)")
        r = identify_model(t, x, f, model=args.model, blocks=args.blocks or 1, heldout=held, smooth_s=smooth)
    r.save(args.out)
    extra = f", held-out {100 * r.heldout_normalised_rms_error:.2f}%" if r.heldout_normalised_rms_error is not None else ""
    print(f"wrote {args.out}: RMS force error {r.rms_error_n:.4g} N ({100 * r.normalised_rms_error:.2f}% of the force "
          f"range{extra}); {r.evaluations} model runs in {r.seconds:.1f} s; model driven by x smoothed over {smooth:g} s")
    return 0


def _identify_inverse(args) -> int:
    from ..emps import load
    from ..identify.inverse import identify_inverse

    for name, default in (("smooth", None), ("method", "lsq"), ("heldout", None)):
        if getattr(args, name) != default:
            raise InputError(f"invalid --{name}: it applies to --inverse kernel (or t,x,friction data); the protocol "
                             f"fits by least squares and holds out with --train-fraction")
    import json

    from ..identify.compare import fit_record_with_folds
    from ..identify.validate import cross_validate, flags, reduction, unpinned
    from ..models.axis import UNITS

    records = [load(path, force_gain_n_per_v=args.force_gain, axis=args.axis) for path in args.data]
    data = records[0] if len(records) == 1 else records
    kw = dict(model=args.model, blocks=args.blocks, terms=args.terms or "viscous,offset",
              map_harmonics=args.map_harmonics, map_period_m=args.map_period, map_points=args.map_points,
              map_smoothness=args.map_smoothness, max_speed=args.max_speed, map_max_speed=args.map_max_speed,
              cutoff_hz=args.cutoff_hz,
              drop=args.drop, decimation=args.decimation, bounds=parse_bounds(args.bound, args.axis),
              hold=parse_holds(args.hold, args.axis) or None)
    r = identify_inverse(data, train_fraction=args.train_fraction, **kw)
    cv = None
    if args.folds:
        bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm

            bar = tqdm(total=args.folds, desc=f"{args.model}: folds", unit="fold", leave=False)
        cv = cross_validate(data, folds=args.folds, progress=(lambda i: bar.update()) if bar else None, **kw)
        if bar is not None:
            bar.close()
    d = fit_record_with_folds(r, cv.to_dict() if cv is not None else None)
    flagged = flags(r)
    d["fit"]["flags"] = flagged
    from pathlib import Path

    Path(args.out).write_text(json.dumps(d, indent=2))  # a rotary fit's names are rotary already
    u = UNITS[args.axis]
    lo, hi = r.intervals["mass_kg"]
    held = (f", held-out {r.relerr_heldout_percent:.3f}%" if r.relerr_heldout_percent is not None else "")
    folds = (f"; cross-validated {cv.mean:.3f}% (worst fold {cv.worst:.3f}%, {len(cv.errors)} folds)" if cv else "")
    print(f"wrote {args.out}: {args.model} with {', '.join(r.terms) or 'no terms'}"
          + (f", {len(records)} records" if len(records) > 1 else "")
          + f"; {u.mass_name} {r.mass_kg:.5g} {u.mass} (95%: {lo:.5g} to {hi:.5g}; with the model's parameters free "
          f"±{1.96 * (r.mass_std_joint or 0.0):.3g}); relerr {r.relerr_percent:.3f}%{held}{folds} on the decimated "
          f"{u.force_name}; {r.parameters} parameters, {r.evaluations} model runs in {r.seconds:.1f} s")
    for f in flagged:
        print(f"flagged: {f}")
    plan = reduction(r, args.model, args.blocks or 1) if flagged else None
    if plan is not None:
        print("without that freedom: " + (f"--blocks {plan['elements']}" if "elements" in plan else
                                          f"--model {plan['model']}" if "model" in plan else
                                          " ".join(f"--hold {k}={v}" for k, v in plan["hold"].items())))
    loose = unpinned(r)
    print("not pinned down by these data (95% interval wider than +-50%): " + (", ".join(loose) if loose else "none"))
    return 0


def _identify_rig(args) -> int:
    from ..identify.motion import read_motion_csv
    from ..identify.rig import identify_from_rig, read_rig_csv

    t, x, u = read_rig_csv(args.data)
    held = read_motion_csv(args.heldout) if args.heldout else None
    smooth = 1e-3 if args.smooth is None else args.smooth
    r = identify_from_rig(t, x, u, blocks=args.blocks, method=args.method, seed=args.seed, heldout=held,
                          smooth_s=smooth, progress=sys.stderr.isatty())
    r.save(args.out)
    i = r.identification
    lo, hi = r.intervals["mass_kg"]
    loose = [k for k, ok in r.pinned.items() if not ok]
    extra = f", held-out friction {100 * i.heldout_normalised_rms_error:.2f}%" if i.heldout_normalised_rms_error is not None else ""
    print(f"wrote {args.out}: mass {r.mass_kg:.5g} kg (95%: {lo:.5g} to {hi:.5g}); RMS residual {r.rms_residual_n:.4g} N "
          f"({100 * i.normalised_rms_error:.2f}% of the force range{extra}); {i.evaluations} model runs in {i.seconds:.1f} s")
    print("not pinned down by these data (95% interval wider than +-50%): " + (", ".join(loose) if loose else "none"))
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    from ..io.files import KNOWN_MODELS

    i = sub.add_parser("identify", help="identify a friction model from measured displacement and friction",
                       description="Fit the model's parameters (GMS: k_i, alpha_i, C and the Stribeck curve) so that "
                                   "the model driven by the measured motion reproduces the measured force. DATA.csv: "
                                   "header t,x,friction (s, m, N), or t,x,u (a rig's record; GMS only).")
    i.add_argument("--data", required=True, metavar="DATA.csv", action="append",
                   help="the record; a rig's t,x,u records may be given several times (one fit, the parameters "
                        "shared, each record's model started at its first sample)")
    i.add_argument("--blocks", type=int, metavar="N", help="elements of a GMS or Maxwell-slip model (required for those)")
    i.add_argument("--out", required=True, metavar="PARAMS.json")
    i.add_argument("--method", choices=["lsq", "pso", "nelder-mead"], default="lsq",
                   help="lsq (default): least squares from a guess read off the data; pso: a particle swarm, then "
                        "simplexes (slower; kept for comparison); nelder-mead: simplexes")
    i.add_argument("--seed", type=int, default=0)
    i.add_argument("--heldout", metavar="DATA2.csv",
                   help="a second data set, t,x,friction, to report the friction error on")
    i.add_argument("--smooth", type=float, default=None, metavar="S",
                   help="t,x,friction: drive the model with x smoothed over S seconds (default 0.01; 0 disables); "
                        "t,x,u: the standard deviation of the Gaussian filter on both sides (default 0.001)")
    i.add_argument("--model", choices=list(KNOWN_MODELS), default="gms", help="the friction model to fit")
    r = i.add_argument_group("a rig's t,x,u record (docs/emps.md)")
    r.add_argument("--inverse", choices=["protocol", "kernel"], default="protocol",
                   help="protocol (default): the EMPS benchmark's filtering and decimation, every model and term; "
                        "kernel: the Gaussian-kernel inverse dynamics of earlier releases (GMS only, --smooth)")
    r.add_argument("--axis", choices=["linear", "rotary"], default="linear",
                   help="rotary: x in rad, u in N·m (or the drive's current), the inertia in kg·m² (per unit of u): "
                        "the same equations; the parameter file names its fields in rotary units")
    r.add_argument("--bound", action="append", metavar="NAME=LOW:HIGH",
                   help="override the search's box of a positive model parameter (repeatable), e.g. c_n_per_s=1:1e4 "
                        "or stribeck.stribeck_velocity_m_per_s=1e-4:0.01")
    r.add_argument("--hold", action="append", metavar="NAME=VALUE",
                   help="hold a positive model parameter instead of searching it (repeatable): a number, or floor or "
                        "ceiling of its box, e.g. stribeck.shape=1 or sigma1_n_s_per_m=floor")
    r.add_argument("--folds", type=int, default=0, metavar="K",
                   help="blocked cross-validation over K contiguous segments (K groups of records, for several), "
                        "written into the fit record (default 0: none)")
    r.add_argument("--terms", metavar="LIST", default=None,
                   help="comma-separated terms beside the model: viscous, asymmetry, offset, position-map "
                        "(default viscous,offset)")
    r.add_argument("--force-gain", type=float, default=None, metavar="N_PER_V",
                   help="u is in volts: the force is N_PER_V * u")
    r.add_argument("--train-fraction", type=float, default=None, metavar="F",
                   help="fit on t < t0 + F (t_end - t0) and report the relative error on the rest (held out)")
    r.add_argument("--cutoff-hz", type=positive_float("cutoff-hz"), default=100.0, metavar="HZ",
                   help="the Butterworth low-pass on x (default 100 Hz, the benchmark's)")
    r.add_argument("--decimation", type=whole_number("decimation", 1), default=10, metavar="R",
                   help="decimation of the regression (default 10)")
    r.add_argument("--drop", type=whole_number("drop", 0), default=49, metavar="N",
                   help="samples dropped at the start (default 49)")
    r.add_argument("--map-harmonics", type=whole_number("map-harmonics", 1), default=None, metavar="N",
                   help="the position map's order (default 3; with --map-points, the order the record resolves); "
                        "an order beyond what the record resolves is an error naming the limit")
    r.add_argument("--map-points", type=whole_number("map-points", 3), default=None, metavar="K",
                   help="the identified map as a periodic table of K points (default: a harmonic series)")
    r.add_argument("--map-smoothness", type=smoothness, default=None, metavar="W",
                   help="the map's roughness penalty: a weight >= 0, or 'folds' to choose it by cross-validation "
                        "(default: none for at most 8 harmonics, folds for more or a table)")
    r.add_argument("--max-speed", type=positive_float("max-speed"), default=None, metavar="V",
                   help="fit on the samples moving slower than V alone (m/s, rad/s rotary): where the drive's "
                        "force at speed is not what the model sees")
    r.add_argument("--map-max-speed", type=positive_float("map-max-speed"), default=None, metavar="V",
                   help="the position map from the samples slower than V alone, then the rest from every sample "
                        "with the map held")
    r.add_argument("--map-period", type=positive_float("map-period"), default=None, metavar="M",
                   help="the position map's period (default: the record's stroke)")
    i.set_defaults(run=run)


def smoothness(text: str):
    """``--map-smoothness``: 'folds' or a number >= 0."""
    if text == "folds":
        return text
    try:
        v = float(text)
    except ValueError:
        v = float("nan")
    if not (v >= 0 and v != float("inf")):
        import argparse

        raise argparse.ArgumentTypeError(f"invalid map-smoothness = {text!r}: a number >= 0 or 'folds'")
    return v
