"""What the command line's three commands share: the options' spellings and help, the
name=value lists, the limits, the exit statuses."""

from __future__ import annotations

import argparse
import re
import sys

from sweep import params

# the options' help: the model's from its table (sweep.params.MODEL), then the numerics'
OPTION_HELP = {name: p.help for name, p in params.MODEL.items()}
OPTION_HELP |= {
    "M": "number of beam unknowns (h = 1/M)",
    "T": "simulated time",
    "dt": "largest time step: the step itself where T and --output-dt are whole multiples of "
    "it, else the largest below it that puts whole steps between the samples (attribute "
    "time_step)",
    "alpha": "HHT α in [−1/3, 0]",
    "scheme": "contact/slider scheme",
    "forcing": "support-motion variant (numerics §3)",
    "output_dt": "recording interval, any > 0 (see --dt)",
}


def option(parser: argparse.ArgumentParser, name: str, **kwargs) -> argparse.Action:
    """The option of the parameter ``name`` (``output_dt``), spelled with hyphens
    (``--output-dt``); :class:`Parser` takes the underscore spelling too."""
    return parser.add_argument("--" + name.replace("_", "-"), **kwargs)


def hyphenated(token: str) -> str:
    """``--output_dt`` → ``--output-dt`` (and ``--output_dt=1e-3``); any other token as is."""
    name, equals, value = token.partition("=")
    if "_" in name and re.fullmatch(r"--[A-Za-z0-9]\w*", name):
        return name.replace("_", "-") + equals + value
    return token


class Parser(argparse.ArgumentParser):
    """argparse, with the underscore spelling of an option (``--output_dt``, the Python
    keyword's, which earlier versions took) as a hidden alias of its hyphenated one: help
    shows only the hyphens, and an abbreviation (``--output``) is not ambiguous between the
    two spellings, as a second, hidden option would make it."""

    def parse_known_args(self, args: list[str] | None = None, namespace=None):
        args = sys.argv[1:] if args is None else list(args)
        return super().parse_known_args([hyphenated(str(a)) for a in args], namespace)


def add_limit_option(p: argparse.ArgumentParser) -> None:
    from sweep.spec import LIMITS_DEFAULTS

    p.add_argument(
        "--limit",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="raise a limit checked before any work (repeatable; inf for none): "
        + ", ".join(f"{k} [{v:.3g}]" for k, v in LIMITS_DEFAULTS.items()),
    )


def parse_limits(items: list[str]) -> dict:
    """``["max_points=2e9"]`` → {"max_points": 2e9} (sweep.spec.limits validates the values)."""
    return parse_pairs("--limit", items, "max_points=2e7")


def parse_pairs(option: str, items: list[str], example: str) -> dict:
    """``["m=0.1", "d=0"]`` → {"m": 0.1, "d": 0.0}, refusing anything else clearly."""
    pairs = {}
    for item in items:
        name, eq, value = item.partition("=")
        if not eq:
            raise ValueError(f"{option} takes name=value pairs (e.g. {example}), got {item!r}")
        try:
            pairs[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"{option} {name.strip()} must be a number, got {value!r}") from None
    return pairs


def parse_sel(items: list[str]) -> dict:
    """``["m=0.1", "d=0", "direction=up"]`` → {"m": 0.1, "d": 0.0, "direction": "up"}."""
    labels = [i for i in items if i.partition("=")[0].strip() == "direction"]
    sel = parse_pairs("--sel", [i for i in items if i not in labels], "m=0.1")
    for item in labels:
        sel["direction"] = item.partition("=")[2].strip()
    return sel


def path_exists(path) -> bool:
    """Path.exists, False for a name too long to exist (OSError ENAMETOOLONG from a stat)."""
    try:
        return path.exists()
    except OSError:
        return False


# exit statuses: 0 done; 1 could not go on (store, scheduler, a run the kernel stopped);
# 2 input refused; 3 a sweep finished with failed chunks (rerun to retry); 130 Ctrl-C
EXIT_FAILED, EXIT_REFUSED, EXIT_FAILED_CHUNKS, EXIT_INTERRUPTED = 1, 2, 3, 130
