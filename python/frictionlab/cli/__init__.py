"""The ``frictionlab`` command line: one module per command (``simulate``, ``track``, ``identify``,
``compare-models``, ``predict``, ``export``, ``experiment``, ``rig``, ``sweep``, ``league``, ``actuator``, ``fmu``, ``reproduce``, ``demo``), each with its
``add(sub)`` (its parser) and ``run(args)``; a new command is a module and its line in :data:`COMMANDS`.

Errors are reported as one line ``frictionlab: error: ...`` with a non-zero exit status
(2 for invalid input, 1 for a run that could not finish); never a traceback.

Each command's ``run`` imports what it needs inside the function: the parser of every command is
built on every call (``frictionlab --help`` included), and a command's modules (scipy's optimisers
and filters, pandas, matplotlib, the studies, Dask) would otherwise load for all of them. This is the
package's one deliberate use of function-local imports of its own modules.
"""
from __future__ import annotations

import argparse
import sys
from typing import List, Optional

from .._errors import InputError, SimulationError
from . import actuator
from . import compare_models
from . import demo
from . import experiment
from . import export
from . import fmu
from . import identify
from . import league
from . import predict
from . import reproduce
from . import rig
from . import simulate
from . import sweep
from . import track
from ._common import EXIT_INPUT, EXIT_RUN

__all__ = ["main", "build_parser", "COMMANDS", "EXIT_INPUT", "EXIT_RUN"]

#: The commands, in the order ``frictionlab --help`` lists them.
COMMANDS = (simulate, track, identify, compare_models, predict, export, experiment, rig, sweep, league, actuator, fmu,
            reproduce, demo)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="frictionlab", description="Friction modelling, identification and compensation "
                                                                 "for precision motion control.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add(sub)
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
