"""The ``frictionlab`` command line.

Errors are reported as one line ``frictionlab: error: ...`` with a non-zero exit status
(2 for invalid input, 1 for a run that could not finish); never a traceback.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List, Optional

from ._errors import InputError, SimulationError

EXIT_INPUT = 2
EXIT_RUN = 1


def _positive_float(name: str):
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid {name} = {text!r}: expected a number") from None
        if not (v > 0.0) or v == float("inf"):
            raise argparse.ArgumentTypeError(f"invalid {name} = {text!r}: it must be a finite number > 0")
        return v
    return parse


def _whole_number(name: str, least: int):
    def parse(text: str) -> int:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid {name} = {text!r}: expected a whole number") from None
        if not v.is_integer():
            raise argparse.ArgumentTypeError(f"invalid {name} = {text!r}: it must be a whole number")
        if v < least:
            raise argparse.ArgumentTypeError(f"invalid {name} = {text!r}: it must be >= {least}")
        return int(v)
    return parse


def _seconds_or_paper(text: str):
    if text == "paper":
        return text
    try:
        return _positive_float("adapt-first")(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(
            f"invalid adapt-first = {text!r}: expected seconds (a finite number > 0) or 'paper'") from None


def _cmd_simulate(args) -> int:
    from .io import load_plant, read_force_csv
    from .models import Plant
    from .simulate import ForceProfile, simulate

    plant = load_plant(args.params) if args.params else Plant.paper()
    t, u = read_force_csv(args.force)
    result = simulate(plant, ForceProfile(t, u), dt=args.dt)
    result.to_csv(args.out)
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        axes = result.plot()
        axes[0].figure.savefig(args.plot, dpi=120)
        plt.close(axes[0].figure)
    print(f"wrote {args.out}: {len(result.time)} rows, {int(result.breakaway_counts.sum() + result.stick_counts.sum())} "
          f"switches, {result.steps} steps of at most {args.dt:g} s")
    return 0


def _add_loop_options(parser) -> None:
    """--encoder-resolution ... --force-resolution: the loop between plant and controller."""
    g = parser.add_argument_group("sensing and actuation (default: ideal)")
    g.add_argument("--encoder-resolution", type=_positive_float("encoder-resolution"), metavar="M",
                   help="quantise the measured position to M metres (precision stages: 1e-9 to 1e-8)")
    g.add_argument("--position-noise", type=_positive_float("position-noise"), metavar="M",
                   help="Gaussian position noise of standard deviation M metres (seeded by --seed)")
    g.add_argument("--velocity", choices=["exact", "difference", "filtered"], default="exact",
                   help="the controllers' velocity: the plant's, the backward difference of the measured position, "
                        "or that difference low-pass filtered at --velocity-cutoff (default: exact)")
    g.add_argument("--velocity-cutoff", type=_positive_float("velocity-cutoff"), default=1000.0, metavar="HZ",
                   help="cut-off of the filtered velocity (default 1000 Hz)")
    g.add_argument("--delay-samples", type=_whole_number("delay-samples", 0), default=0, metavar="N",
                   help="computation delay: the force commanded at a sample acts N samples later")
    g.add_argument("--u-max", type=_positive_float("u-max"), metavar="N",
                   help="actuator saturation |u| <= N newtons (the adaptive compensator is told it: its laws pause while saturated)")
    g.add_argument("--force-resolution", type=_positive_float("force-resolution"), metavar="N",
                   help="quantise the applied force to N newtons (a DAC)")


def _loop(args) -> dict:
    """The sensing and actuation of the loop options (``_add_loop_options``)."""
    from . import control as c

    return dict(sensing=c.Sensing(encoder_resolution_m=args.encoder_resolution or 0.0,
                                  position_noise_m=args.position_noise or 0.0, velocity=args.velocity,
                                  velocity_cutoff_hz=args.velocity_cutoff, seed=args.seed),
                actuation=c.Actuation(delay_samples=args.delay_samples, u_max_n=args.u_max,
                                      force_resolution_n=args.force_resolution or 0.0))


def _cmd_track(args) -> int:
    from . import control as c
    from .io import load_plant
    from .models import Plant

    plant = load_plant(args.params) if args.params else Plant.paper()
    loop = _loop(args)
    entry = c.CONTROLLERS[args.controller]
    if args.friction_params and not entry.uses_model:
        raise ValueError(f"invalid --friction-params: only the "
                         f"{' and '.join(e.name for e in c.CONTROLLERS.values() if e.uses_model)} controllers use it "
                         f"(got --controller {args.controller})")
    options = {"follow": None if args.friction_drive == "desired" else args.friction_drive,
               "observer_gain_per_s": args.observer_gain}
    flags = {"follow": "--friction-drive", "observer_gain_per_s": "--observer-gain"}
    for k, v in options.items():
        if v is not None and k not in entry.options:
            users = [e.name for e in c.CONTROLLERS.values() if k in e.options]
            raise ValueError(f"invalid {flags[k]}: only the {' and '.join(users)} controller uses it "
                             f"(got --controller {args.controller})")
    if "u_max_n" in entry.options:
        options["u_max_n"] = args.u_max  # the loop's limit, told to the controller
    model = load_plant(args.friction_params) if args.friction_params else None
    if args.controller == "lugre-observer" and (model or plant).friction.kind != "lugre":
        raise ValueError(f"invalid --controller lugre-observer: it needs a LuGre model, and "
                         f"{'--friction-params' if args.friction_params else 'the plant'} has a "
                         f"{(model or plant).friction.kind} one; give --friction-params with a LuGre model "
                         f"(frictionlab identify --model lugre, or compare-models, writes one)")
    ctrl = c.make_controller(args.controller, plant, model=model, **options)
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
        print(f"adapted for {how}: RMS error {run.rms(t0, t0 + 0.25 * (t1 - t0)):.3e} m in the first quarter, "
              f"{run.rms(t0 + 0.75 * (t1 - t0)):.3e} m in the last")
    t_end = args.t_end if args.t_end is not None else c.REFERENCE_T_END[args.reference]
    r = c.track(plant, ctrl, c.named_reference(args.reference, args.seed), t_end=t_end, sample_s=args.sample,
                record_every=args.record_every, progress=sys.stderr.isatty(), description=args.controller, **loop)
    r.to_csv(args.out)
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        axes = r.plot()
        axes[0].set_title(f"{args.controller} on {args.reference}")
        axes[0].figure.savefig(args.plot, dpi=120)
        plt.close(axes[0].figure)
    print(f"wrote {args.out}: {len(r.time)} rows; RMS error {r.rms():.3e} m (second half {r.rms_second_half():.3e} m), "
          f"max {abs(r.error).max():.3e} m")
    return 0


def _header(path) -> List[str]:
    try:
        with open(path, newline="") as fh:
            return [h.strip() for h in fh.readline().split(",")]
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}") from None


def _cmd_identify(args) -> int:
    from .identify import identify_gms, read_motion_csv
    from .model_selection import identify_model

    header = _header(args.data)
    if args.blocks is None and args.model in ("gms", "maxwell-slip"):
        raise InputError(f"missing --blocks: the {args.model} model needs its number of elements")
    if "u" in header and "friction" not in header:
        if args.model != "gms":
            raise InputError(f"invalid --model {args.model}: identification from a rig's t,x,u data fits GMS only; "
                             f"give t,x,friction data to fit {args.model}")
        return _identify_rig(args)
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


def _counts(text: str) -> List[int]:
    try:
        if "-" in text:
            lo, hi = (int(v) for v in text.split("-", 1))
            counts = list(range(lo, hi + 1))
        else:
            counts = [int(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"invalid --blocks {text!r}: expected a range 'N-M' or a list 'N,M,...' of integers") from None
    return counts  # compare_models checks the counts themselves


def _cmd_compare_models(args) -> int:
    from .identify import read_motion_csv
    from .model_selection import compare_models

    train, held = read_motion_csv(args.data), read_motion_csv(args.heldout)
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    table = compare_models(train, held, blocks=_counts(args.blocks), models=models, smooth_s=args.smooth,
                           out=args.out)
    out = Path(args.out)
    print(table.drop(columns="fitted").to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print(f"wrote {out / 'models.csv'}, {out / 'models.md'}, {out / 'heldout.png'}, one figure per model in "
          f"{out / 'heldout'} and {len(table)} parameter files in {out / 'params'}")
    return 0


def _identify_rig(args) -> int:
    from .identify import read_motion_csv
    from .identify_rig import identify_from_rig, read_rig_csv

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


def _cmd_experiment(args) -> int:
    from .io import write_csv
    from .rig import describe, experiment

    t, x = experiment(args.kind, sample_s=args.sample, duration_s=args.duration)
    write_csv(args.out, {"t": t, "x": x})
    print(f"wrote {args.out}: {len(t)} samples over {t[-1]:g} s, travel {x.min():.3g} to {x.max():.3g} m")
    print(describe(args.kind))
    return 0


def _cmd_rig(args) -> int:
    from . import control as c
    from .io import load_plant, read_csv_columns, write_csv
    from .rig import run_rig

    plant = load_plant(args.params)
    ref = read_csv_columns(args.experiment, ["t", "x"])
    ctrl = {"pd": c.PID.paper_pd(), "pid": c.PID.paper_pid()}[args.controller]
    t, xm, u, r = run_rig(plant, ref["t"], ref["x"], controller=ctrl, sample_s=args.sample, **_loop(args))
    write_csv(args.out, {"t": t, "x": xm, "u": u})
    if args.truth:
        write_csv(args.truth, {"t": t, "x": r.x, "friction": r.friction})
    print(f"wrote {args.out}: {len(t)} samples of t,x,u (measured position, commanded force); tracking RMS "
          f"{r.rms():.3e} m" + (f"; the true motion and friction in {args.truth}" if args.truth else ""))
    return 0


def _cmd_sweep(args) -> int:
    from .sweep import run_sweep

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


def _cmd_reproduce(args) -> int:
    from tqdm import tqdm

    from .paper import lugre1995, reproduce

    if args.paper == "lugre-1995":
        if args.full:
            raise ValueError("invalid --full: only the nilkhamhang-sano reproduction writes every-sample CSVs")
        lines = lugre1995.reproduce(Path(args.out), quick=args.quick)
    else:
        lines = reproduce(Path(args.out), quick=args.quick, full=args.full)
    for line in lines:
        tqdm.write(line)  # above the progress bar, not through it
    return 0


def _cmd_demo(args) -> int:
    from .demo import run_demo

    for line in run_demo(Path(args.out)):
        print(line)
    return 0


def build_parser() -> argparse.ArgumentParser:
    from .control import CONTROLLERS, REFERENCE_T_END
    from .io import KNOWN_MODELS

    from .simulate import DEFAULT_DT_S

    p = argparse.ArgumentParser(prog="frictionlab", description="Friction modelling, identification and compensation "
                                                                 "for precision motion control.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("simulate", help="apply a force profile to the plant and record the response",
                       description="Apply FORCE.csv (header t,u; u held from its row's time to the next; the run ends "
                                   "at the last t) to the plant and write the state at every row to OUT.csv.")
    s.add_argument("--force", required=True, metavar="FORCE.csv")
    s.add_argument("--out", required=True, metavar="OUT.csv")
    s.add_argument("--params", metavar="PARAMS", help="plant parameters, .toml or .json (default: the paper's plant)")
    s.add_argument("--dt", type=_positive_float("dt"), default=DEFAULT_DT_S, metavar="SECONDS",
                   help=f"largest integration step (default {DEFAULT_DT_S:g} s)")
    s.add_argument("--plot", metavar="FIG.png", help="also save a figure of the run")
    s.set_defaults(run=_cmd_simulate)

    t = sub.add_parser("track", help="closed-loop tracking with the paper's controllers",
                       description="Run a controller (paper gains, documented defaults) on the plant following a "
                                   "reference; write t,x_ref,x,u,friction (and the adaptive estimates and V) to OUT.csv.")
    t.add_argument("--controller", required=True, choices=list(CONTROLLERS),
                   help="; ".join(f"{e.name}: {e.help}" for e in CONTROLLERS.values()))
    t.add_argument("--observer-gain", type=float, default=None, metavar="K",
                   help="lugre-observer only: k, the observer's gain on the position error [1/s] (default 1000)")
    t.add_argument("--friction-params", metavar="P", help="model-based and lugre-observer: the friction model (and "
                   "mass_kg) it compensates, .toml or .json, e.g. what `frictionlab identify` wrote (default: the "
                   "plant's own; the LuGre observer needs a LuGre model)")
    t.add_argument("--friction-drive", choices=["desired", "measured", "both"], default="desired",
                   help="model-based only: the motion its friction model follows (default: desired, feedforward)")
    t.add_argument("--reference", required=True, choices=list(REFERENCE_T_END))
    t.add_argument("--t-end", type=_positive_float("t-end"), metavar="S",
                   help="duration (default per reference: " + ", ".join(f"{k} {v:g} s" for k, v in REFERENCE_T_END.items()) + ")")
    t.add_argument("--seed", type=int, default=0, help="seed of the random-step levels and multisine phases")
    t.add_argument("--adapt-first", type=_seconds_or_paper, metavar="S|paper",
                   help="adaptive only: first adapt for S seconds on the multisine from Table I's initial estimates, "
                        "or 'paper': the staged schedule behind Table I (docs/paper-notes.md)")
    t.add_argument("--sample", type=_positive_float("sample"), default=1e-4, metavar="S",
                   help="controller sample period (default 1e-4 s)")
    t.add_argument("--params", metavar="PARAMS", help="plant parameters, .toml or .json (default: the paper's plant)")
    t.add_argument("--record-every", type=_whole_number("record-every", 1), default=1, metavar="N",
                   help="write every N-th sample (the last is always written); long runs need it")
    _add_loop_options(t)
    t.add_argument("--plot", metavar="FIG.png")
    t.add_argument("--out", required=True, metavar="OUT.csv")
    t.set_defaults(run=_cmd_track)

    i = sub.add_parser("identify", help="identify a friction model from measured displacement and friction",
                       description="Fit the model's parameters (GMS: k_i, alpha_i, C and the Stribeck curve) so that "
                                   "the model driven by the measured motion reproduces the measured force. DATA.csv: "
                                   "header t,x,friction (s, m, N), or t,x,u (a rig's record; GMS only).")
    i.add_argument("--data", required=True, metavar="DATA.csv")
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
    i.set_defaults(run=_cmd_identify)

    c = sub.add_parser("compare-models", help="fit every friction model and rank them on held-out data",
                       description="Fit GMS and Maxwell-slip (once per element count), LuGre, Dahl, the "
                                   "elasto-plastic and the static model to TRAIN.csv (t,x,friction) by least squares; rank them by "
                                   "their NRMS force error on VAL.csv. Writes DIR/models.csv, models.md, heldout.png "
                                   "(and heldout/MODEL.png for each) and each fitted model's parameter file in "
                                   "DIR/params/.")
    c.add_argument("--data", required=True, metavar="TRAIN.csv")
    c.add_argument("--heldout", required=True, metavar="VAL.csv")
    c.add_argument("--out", required=True, metavar="DIR")
    c.add_argument("--blocks", default="1-6", metavar="N-M",
                   help="element counts for GMS and Maxwell-slip, a range 'N-M' or a list 'N,M,...' (default 1-6)")
    c.add_argument("--models", default=",".join(KNOWN_MODELS), metavar="LIST",
                   help=f"which models, comma-separated (default: all, {','.join(KNOWN_MODELS)})")
    c.add_argument("--smooth", type=float, default=0.01, metavar="S",
                   help="drive the models with x smoothed over S seconds (default 0.01; 0 disables)")
    c.set_defaults(run=_cmd_compare_models)

    e = sub.add_parser("experiment", help="write an experiment's reference trajectory to run on a stage",
                       description="Write REF.csv (t,x) for your position loop to track, and say how to record it.")
    e.add_argument("--kind", required=True, choices=["stribeck", "presliding", "identification"])
    e.add_argument("--out", required=True, metavar="REF.csv")
    e.add_argument("--sample", type=_positive_float("sample"), default=1e-4, metavar="S",
                   help="sample period of the reference (default 1e-4 s)")
    e.add_argument("--duration", type=_positive_float("duration"), metavar="S",
                   help="identification only: its length (default 4 s)")
    e.set_defaults(run=_cmd_experiment)

    g = sub.add_parser("rig", help="run an experiment on a virtual rig and record what a drive records",
                       description="A position loop (the paper's PID by default) on the plant of PARAMS tracks REF.csv "
                                   "through the sensing options; writes t,x,u (measured position, commanded force).")
    g.add_argument("--params", required=True, metavar="PARAMS", help="the rig's (hidden) plant, .toml or .json")
    g.add_argument("--experiment", required=True, metavar="REF.csv", help="t,x, as `frictionlab experiment` writes")
    g.add_argument("--out", required=True, metavar="DATA.csv")
    g.add_argument("--controller", choices=["pid", "pd"], default="pid")
    g.add_argument("--sample", type=_positive_float("sample"), default=1e-4, metavar="S",
                   help="the loop's sample period (default 1e-4 s)")
    g.add_argument("--seed", type=int, default=0, help="seed of the position noise")
    g.add_argument("--truth", metavar="TRUTH.csv", help="also write the true t,x,friction (to check an identification)")
    _add_loop_options(g)
    g.set_defaults(run=_cmd_rig)

    w = sub.add_parser("sweep", help="a Monte Carlo sweep of closed-loop runs (plant mismatch, sensing, seeds)",
                       description="Run every run of SWEEP.toml (docs/sweeps.md) and write DIR/results.csv (one row per "
                                   "run: its parameters and metrics), DIR/summary.md and figures. Resumes an "
                                   "interrupted sweep.")
    w.add_argument("--config", required=True, metavar="SWEEP.toml")
    w.add_argument("--out", required=True, metavar="DIR")
    w.add_argument("--workers", type=_whole_number("workers", 0), default=0, metavar="N",
                   help="threads of each local batch (default 0: one per core)")
    w.add_argument("--chunk", type=_whole_number("chunk", 1), default=16, metavar="N",
                   help="runs per batch call, or per Dask task (default 16)")
    where = w.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="run the chunks on a Dask cluster (tcp://host:port)")
    where.add_argument("--dask-local", type=_whole_number("dask-local", 1), metavar="N",
                       help="start a Dask LocalCluster of N worker processes on this machine and use it")
    w.set_defaults(run=_cmd_sweep)

    r = sub.add_parser("reproduce", help="reproduce the paper's Figs. 3-7 and Table I into a folder",
                       description="Figures (PNG + CSV), table1.csv/.md, summary.json and report.md into OUT. "
                                   "--paper lugre-1995: the LuGre benchmark of Canudas de Wit et al. (1995) instead "
                                   "(presliding, hysteresis loops, stick-slip, hunting; figures and summary.json).")
    r.add_argument("--out", required=True, metavar="DIR")
    r.add_argument("--paper", choices=["nilkhamhang-sano", "lugre-1995"], default="nilkhamhang-sano",
                   help="which paper to reproduce (default: Nilkhamhang & Sano's, the GMS compensator)")
    r.add_argument("--quick", action="store_true", help="shortened runs (seconds), for tests")
    r.add_argument("--full", action="store_true",
                   help="fig4.csv and fig5.csv at every controller sample (50 MB) instead of every 50th row (1 MB)")
    r.set_defaults(run=_cmd_reproduce)

    d = sub.add_parser("demo", help="a demonstration run of the paper's plant, with figures")
    d.add_argument("--out", default="results", metavar="DIR")
    d.set_defaults(run=_cmd_demo)
    return p


def main(argv: Optional[List[str]] = None) -> int:
    import warnings

    # a warning is one line, like an error
    warnings.showwarning = lambda message, category, *_a, **_k: print(f"frictionlab: warning: {message}",
                                                                      file=sys.stderr)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (InputError, ValueError, TypeError) as e:
        # a value of the wrong type in a file or an option is bad input too
        print(f"frictionlab: error: {e}", file=sys.stderr)
        return EXIT_INPUT
    except (SimulationError, RuntimeError) as e:
        print(f"frictionlab: error: {e}", file=sys.stderr)
        return EXIT_RUN
    except OSError as e:
        print(f"frictionlab: error: {e.filename or ''}: {e.strerror}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("frictionlab: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
