"""Command line: ``python -m sweep run [grid.toml]`` (a sweep), ``simulate`` (one run),
``plot`` (a store's maps, or a branch) and ``orbit`` (a periodic orbit or its branch); each
command's options and work are in ``maps``, ``simulate`` and ``orbit``, what
they share in ``options``."""

from __future__ import annotations

import argparse
import sys

from sweep.cli.maps import add_plot, add_run, run_plot, run_sweep
from sweep.cli.options import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_REFUSED, Parser
from sweep.cli.orbit import add_orbit, run_orbit
from sweep.cli.simulate import add_simulate, run_simulate
from sweep.errors import SweepError

DESCRIPTION = (
    "The beam with a slider: `run` a sweep over a grid into netCDF maps, `simulate` one run, "
    "`plot` the maps of a sweep's file (or a branch), `orbit` a periodic orbit or its branch."
)


def _number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def join_negative_values(argv: list[str]) -> list[str]:
    """``--alpha -1e-2`` → ``--alpha=-1e-2``: argparse takes a token that starts with '-' and
    is not a plain ``-1`` or ``-.5`` for an option, so ``-1e-2`` and ``-inf`` would be refused
    as unknown options instead of reaching the parameter's own check."""
    out: list[str] = []
    for token in argv:
        previous = out[-1] if out else ""
        if (
            token.startswith("-")
            and _number(token)
            and previous.startswith("--")
            and "=" not in previous
        ):
            out[-1] = f"{previous}={token}"
        else:
            out.append(token)
    return out


def _warning_line(message, category, filename, lineno, line=None) -> str:
    """A warning as one line for the shell (not the file and source line of the call)."""
    return f"warning: {message}\n"


def main(argv: list[str] | None = None) -> int:
    import warnings

    shown = warnings.formatwarning
    warnings.formatwarning = _warning_line
    try:
        return _main(list(sys.argv[1:] if argv is None else argv))
    except KeyboardInterrupt:  # before _main's own handler: its parser imports matplotlib
        sys.stderr.write("interrupted while starting: nothing was done\n")
        return EXIT_INTERRUPTED
    finally:
        warnings.formatwarning = shown


def _written_before(args: argparse.Namespace) -> str:
    """What a Ctrl-C leaves: an interrupted plot said "nothing was written" after three of
    its figures were. A sweep has said what it keeps (its chunks) already."""
    if args.written:
        names = ", ".join(str(p) for p in args.written)
        return f"; {len(args.written)} file(s) written before it are kept: {names}"
    return "" if args.command == "run" else ": nothing was written"


def build_parser() -> argparse.ArgumentParser:
    """The command line's parser: ``run``, ``simulate``, ``plot``, ``orbit`` and ``--version``."""
    from sweep.version import __version__

    parser = Parser(prog="python -m sweep", description=DESCRIPTION)
    parser.add_argument(
        "--version", action="version", version=f"beam-slider-sweep {__version__}",
        help="print the package's version and exit",
    )  # fmt: skip
    sub = parser.add_subparsers(dest="command", required=True)
    add_run(sub)
    add_simulate(sub)
    add_plot(sub)
    add_orbit(sub)
    return parser


def _main(argv: list[str]) -> int:
    parser = build_parser()
    args = parser.parse_args(join_negative_values(argv))
    args.written = []  # the files a command has written, for the message of a Ctrl-C
    from sweep.errors import SimulationError

    try:
        if args.command == "simulate":
            return run_simulate(args, argv)
        if args.command == "run":
            return run_sweep(args, argv)
        if args.command == "plot":
            return run_plot(args)
        if args.command == "orbit":
            return run_orbit(args, argv)
    except ValueError as err:
        parser.exit(EXIT_REFUSED, f"error: {err}\n")
    except (SweepError, SimulationError) as err:
        parser.exit(EXIT_FAILED, f"error: {err}\n")
    except KeyboardInterrupt:  # a sweep has said what it keeps; the files written are kept
        parser.exit(EXIT_INTERRUPTED, f"interrupted{_written_before(args)}\n")
    return 1
