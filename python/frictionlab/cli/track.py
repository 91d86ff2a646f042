"""`frictionlab track`: a controller of the registry on the plant, following a reference."""
from __future__ import annotations

import sys

from ._common import add_loop_options, loop_parts, positive_float, save_plot, seconds_or_paper, whole_number


def run(args) -> int:
    from .. import control as c
    from ..io.files import load_plant
    from ..models.friction import Plant

    plant = load_plant(args.params) if args.params else Plant.paper()
    loop = loop_parts(args)
    options = {"follow": None if args.friction_drive == "desired" else args.friction_drive,
               "observer_gain_per_s": args.observer_gain, "cutoff_rad_per_s": args.dob_cutoff,
               "order": args.dob_order, "mass_kg": args.dob_mass, "smoothing_band_m_per_s": args.ff_band,
               "rate_per_s": args.fp_rate}
    if "u_max_n" in c.CONTROLLERS[args.controller].options:
        options["u_max_n"] = args.u_max  # the loop's limit, told to the controller
    adaptive_model = args.controller == "adaptive-model"
    if adaptive_model:  # its rule tunes from the loop
        options.update(sample_s=args.sample, delay_samples=args.delay_samples,
                       encoder_resolution_m=args.encoder_resolution or 0.0, position_noise_m=args.position_noise or 0.0)
    options.update(forgetting=args.forgetting, gain=args.adapt_gain, observer_rad_per_s=args.observer_bandwidth)
    model = load_plant(args.friction_params, require_mass=adaptive_model) if args.friction_params else None
    if args.controller == "lugre-observer" and (model or plant).friction.kind != "lugre":
        raise ValueError(f"invalid --controller lugre-observer: it needs a LuGre model, and "
                         f"{'--friction-params' if args.friction_params else 'the plant'} has a "
                         f"{(model or plant).friction.kind} one; give --friction-params with a LuGre model "
                         f"(frictionlab identify --model lugre, or compare-models, writes one)")
    flags = {"controller": "--controller", "model": "--friction-params", "follow": "--friction-drive",
             "observer_gain_per_s": "--observer-gain", "cutoff_rad_per_s": "--dob-cutoff", "order": "--dob-order",
             "mass_kg": "--dob-mass", "smoothing_band_m_per_s": "--ff-band",
             "rate_per_s": "--fp-rate", "forgetting": "--forgetting", "gain": "--adapt-gain",
             "observer_rad_per_s": "--observer-bandwidth"}
    ctrl = c.make_controller(args.controller, plant, model=model, names=flags, **options)
    if args.adapt_first is not None:
        if args.controller != "adaptive":
            raise ValueError(f"invalid --adapt-first: only the adaptive controller adapts (got --controller {args.controller})")
        if args.adapt_first == "paper":
            ctrl, run = c.adapt_in_stages(plant, ctrl, sample_s=args.sample, progress=sys.stderr.isatty(), **loop)
            how = f"{sum(s.seconds for s in c.PAPER_ADAPTATION):g} s in Table I's stages"
        else:
            ctrl, run = c.adapt_first(plant, ctrl, args.adapt_first, sample_s=args.sample, progress=sys.stderr.isatty(),
                                      **loop)
            how = f"{args.adapt_first:g} s on the multisine"
        t0, t1 = run.time[0], run.time[-1]
        print(f"adapted for {how}: RMS error {run.rms(t0, t0 + 0.25 * (t1 - t0)):.3e} {plant.units.position} in the "
              f"first quarter, {run.rms(t0 + 0.75 * (t1 - t0)):.3e} {plant.units.position} in the last")
    t_end = args.t_end if args.t_end is not None else c.REFERENCE_T_END[args.reference]
    r = c.track(plant, ctrl, c.named_reference(args.reference, args.seed), t_end_s=t_end, sample_s=args.sample,
                record_every=args.record_every, progress=sys.stderr.isatty(), description=args.controller, **loop)
    r.to_csv(args.out)
    if args.plot:
        save_plot(r, args.plot, f"{args.controller} on {args.reference}")
    unit = plant.units.position
    print(f"wrote {args.out}: {len(r.time)} rows; RMS error {r.rms():.3e} {unit} (second half {r.rms_second_half():.3e} "
          f"{unit}), max {abs(r.error).max():.3e} {unit}")
    return 0


def add(sub) -> None:
    """Its subcommand on ``sub``."""
    from ..control.closed_loop import CONTROLLERS, REFERENCE_T_END

    t = sub.add_parser("track", help="closed-loop tracking with the paper's controllers",
                       description="Run a controller (paper gains, documented defaults) on the plant following a "
                                   "reference; write t,x_ref,x,u,friction (and the adaptive estimates and V) to OUT.csv.")
    t.add_argument("--controller", required=True, choices=list(CONTROLLERS),
                   help="; ".join(f"{e.name}: {e.help}" for e in CONTROLLERS.values()))
    t.add_argument("--observer-gain", type=float, default=None, metavar="K",
                   help="lugre-observer only: k, the observer's gain on the position error [1/s] (default 1000)")
    t.add_argument("--friction-params", metavar="P", help="model-based, adaptive-model and lugre-observer: the friction model (and "
                   "mass_kg) it compensates, .toml or .json, e.g. what `frictionlab identify` wrote (default: the "
                   "plant's own; the LuGre observer needs a LuGre model)")
    t.add_argument("--friction-drive", choices=["desired", "measured", "both"], default="desired",
                   help="model-based only: the motion its friction model follows (default: desired, feedforward)")
    t.add_argument("--dob-cutoff", type=positive_float("dob-cutoff"), default=None, metavar="W",
                   help="dob, model-based-dob: the observer's bandwidth [rad/s] (default 3000; model-based-dob "
                        "2500), below pi / --sample")
    t.add_argument("--dob-order", type=int, choices=[1, 2], default=None,
                   help="dob, model-based-dob: the observer's order (default 1)")
    t.add_argument("--dob-mass", type=positive_float("dob-mass"), default=None, metavar="KG",
                   help="dob: the observer's nominal mass (default: the plant's)")
    t.add_argument("--ff-band", type=float, default=None, metavar="M_PER_S",
                   help="feedforward, friedland-park: the sign's smoothing band around v = 0 (default 1e-5 m/s; "
                        "0: the bare sign)")
    t.add_argument("--fp-rate", type=positive_float("fp-rate"), default=None, metavar="PER_S",
                   help="friedland-park: the rate k/m its estimate converges at [1/s] (default 1000), below 1 / --sample")
    t.add_argument("--forgetting", type=float, default=None, metavar="L",
                   help="adaptive-model: the forgetting factor a sample, in (0, 1] (default: its rule's, 1 - T_s/1 s)")
    t.add_argument("--adapt-gain", type=float, default=None, metavar="G",
                   help="adaptive-model: the initial covariance's scale, > 0 (default 0.5)")
    t.add_argument("--observer-bandwidth", type=float, default=None, metavar="W",
                   help="adaptive-model: its observer's bandwidth [rad/s], below pi / --sample (0: none; default: "
                        "its rule's, 0.75 / ((delay + 1) T_s))")
    t.add_argument("--reference", required=True, choices=list(REFERENCE_T_END))
    t.add_argument("--t-end", type=positive_float("t-end"), metavar="S",
                   help="duration (default per reference: " + ", ".join(f"{k} {v:g} s" for k, v in REFERENCE_T_END.items()) + ")")
    t.add_argument("--seed", type=int, default=0, help="seed of the random-step levels and multisine phases")
    t.add_argument("--adapt-first", type=seconds_or_paper, metavar="S|paper",
                   help="adaptive only: first adapt for S seconds on the multisine from Table I's initial estimates, "
                        "or 'paper': the staged schedule behind Table I (docs/paper-notes.md)")
    t.add_argument("--sample", type=positive_float("sample"), default=1e-4, metavar="S",
                   help="controller sample period (default 1e-4 s)")
    t.add_argument("--params", metavar="PARAMS", help="plant parameters, .toml or .json (default: the paper's plant)")
    t.add_argument("--record-every", type=whole_number("record-every", 1), default=1, metavar="N",
                   help="write every N-th sample (the last is always written); long runs need it")
    add_loop_options(t)
    t.add_argument("--plot", metavar="FIG.png")
    t.add_argument("--out", required=True, metavar="OUT.csv")
    t.set_defaults(run=run)
