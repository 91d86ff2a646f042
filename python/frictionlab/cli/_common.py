"""What the commands share: argument types, the loop's options, the exit codes."""
from __future__ import annotations

import argparse
from typing import List

from .._errors import InputError

EXIT_INPUT = 2
EXIT_RUN = 1


def positive_float(name: str):
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid {name} = {text!r}: expected a number") from None
        if not (v > 0.0) or v == float("inf"):
            raise argparse.ArgumentTypeError(f"invalid {name} = {text!r}: it must be a finite number > 0")
        return v
    return parse


def whole_number(name: str, least: int):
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


def seconds_or_paper(text: str):
    if text == "paper":
        return text
    try:
        return positive_float("adapt-first")(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(
            f"invalid adapt-first = {text!r}: expected seconds (a finite number > 0) or 'paper'") from None


def add_loop_options(parser) -> None:
    """--encoder-resolution ... --force-resolution: the loop between plant and controller."""
    g = parser.add_argument_group("sensing and actuation (default: ideal)")
    g.add_argument("--encoder-resolution", type=positive_float("encoder-resolution"), metavar="M",
                   help="quantise the measured position to M metres (precision stages: 1e-9 to 1e-8)")
    g.add_argument("--position-noise", type=positive_float("position-noise"), metavar="M",
                   help="Gaussian position noise of standard deviation M metres (seeded by --seed)")
    g.add_argument("--velocity", choices=["exact", "difference", "averaged", "filtered"], default="exact",
                   help="the controllers' velocity: the plant's, the backward difference of the measured position, "
                        "the difference of two-sample means ((x_k - x_{k-2})/2T), or the backward difference "
                        "low-pass filtered at --velocity-cutoff (default: exact)")
    g.add_argument("--velocity-cutoff", type=positive_float("velocity-cutoff"), default=1000.0, metavar="HZ",
                   help="cut-off of the filtered velocity (default 1000 Hz)")
    g.add_argument("--delay-samples", type=whole_number("delay-samples", 0), default=0, metavar="N",
                   help="computation delay: the force commanded at a sample acts N samples later")
    g.add_argument("--u-max", type=positive_float("u-max"), metavar="N",
                   help="actuator saturation |u| <= N newtons (the adaptive compensator is told it: its laws pause while saturated)")
    g.add_argument("--force-resolution", type=positive_float("force-resolution"), metavar="N",
                   help="quantise the applied force to N newtons (a DAC)")


def loop_parts(args) -> dict:
    """The sensing and actuation of the loop options (``add_loop_options``)."""
    from .. import control as c

    return dict(sensing=c.Sensing(encoder_resolution_m=args.encoder_resolution or 0.0,
                                  position_noise_m=args.position_noise or 0.0, velocity=args.velocity,
                                  velocity_cutoff_hz=args.velocity_cutoff, seed=args.seed),
                actuation=c.Actuation(delay_samples=args.delay_samples, u_max_n=args.u_max,
                                      force_resolution_n=args.force_resolution or 0.0))


def csv_header(path) -> List[str]:
    from ..io.table import read_header

    return read_header(path)


def save_plot(result, path, title: str = "") -> None:
    """``result.plot()`` saved to ``path`` (PNG, 120 dpi) without a display; ``title`` on its first axes."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes = result.plot()
    if title:
        axes[0].set_title(title)
    axes[0].figure.savefig(path, dpi=120)
    plt.close(axes[0].figure)


class DaskAndProgress:
    """What a command that runs chunks of runs sets up (``sweep``, ``league``): a progress bar on a
    terminal, and the Dask client its ``--scheduler`` or ``--dask-local N`` asks for (None: local
    batches). A context manager: ``with DaskAndProgress(args, "sweep") as (client, progress): ...``."""

    def __init__(self, args, what: str):
        self.args, self.what = args, what
        self.bar = self.client = self.cluster = None

    def __enter__(self):
        import sys

        if sys.stderr.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=0, desc=self.what, unit="run", leave=False)
        a = self.args
        try:
            if a.scheduler or a.dask_local:
                try:
                    from distributed import Client, LocalCluster
                except ImportError:
                    raise InputError("the Dask path needs dask.distributed: pip install 'dask[distributed]'") from None
                if a.scheduler:
                    try:
                        self.client = Client(a.scheduler, timeout="5s")
                    except (OSError, TimeoutError) as e:
                        raise InputError(f"cannot reach the Dask scheduler at {a.scheduler!r} within 5 s: {e}") from None
                else:
                    self.cluster = LocalCluster(n_workers=a.dask_local, threads_per_worker=1, processes=True,
                                                host="127.0.0.1", dashboard_address=None)
                    self.client = Client(self.cluster)
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self.client, self.progress

    def progress(self, done: int, total: int) -> None:
        if self.bar is not None:
            self.bar.total = total
            self.bar.n = done
            self.bar.refresh()

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False


def add_dask_options(p) -> None:
    """``--workers``, ``--chunk`` and the exclusive ``--scheduler`` / ``--dask-local``."""
    p.add_argument("--workers", type=whole_number("workers", 0), default=0, metavar="N",
                   help="threads of each local batch (default 0: one per core)")
    p.add_argument("--chunk", type=whole_number("chunk", 1), default=16, metavar="N",
                   help="runs per batch call, or per Dask task (default 16)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="run the chunks on a Dask cluster (tcp://host:port)")
    where.add_argument("--dask-local", type=whole_number("dask-local", 1), metavar="N",
                       help="start a Dask LocalCluster of N worker processes on this machine and use it")


def parse_holds(items, axis: str = "linear"):
    """``--hold NAME=VALUE`` (repeatable; VALUE a number, floor or ceiling) as ``{name: value}``, a rotary
    name as its linear one."""
    from ..identify.box import HOLD_WORDS
    from ..models.axis import linear_name

    out = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        value = value.strip()
        if value not in HOLD_WORDS:
            try:
                value = float(value)
            except ValueError:
                value = None
        if not (sep and name.strip()) or value is None:
            raise InputError(f"invalid --hold {item!r}: expected NAME=VALUE (a number, floor or ceiling), e.g. "
                             f"stribeck.shape=1")
        name = name.strip()
        out[linear_name(name, "--hold") if axis == "rotary" else name] = value
    return out


def parse_bounds(items, axis: str = "linear"):
    """``--bound NAME=LOW:HIGH`` (repeatable) as ``{name: (low, high)}``, a rotary name as its linear one."""
    from ..models.axis import linear_name

    out = {}
    for item in items or ():
        name, sep, rng = item.partition("=")
        low, sep2, high = rng.partition(":")
        try:
            pair = (float(low), float(high))
        except ValueError:
            pair = None
        if not (sep and sep2 and name.strip()) or pair is None:
            raise InputError(f"invalid --bound {item!r}: expected NAME=LOW:HIGH, e.g. c_n_per_s=10:1e5")
        name = name.strip()
        out[linear_name(name, "--bound") if axis == "rotary" else name] = pair
    return out
