"""Command line: ``python -m sweep simulate …`` (one run)."""

from __future__ import annotations

import argparse
import sys
import time
from datetime import datetime, timezone

from sweep import params

_HELP = {
    "omega": "drive frequency ω of φ(t) = E sin ωt",
    "E": "drive amplitude",
    "m": "slider mass",
    "kappa": "stop stiffness κ",
    "d": "Kelvin–Voigt viscosity (≥ 0)",
    "g1": "gap to the stop at x − g1",
    "g2": "gap to the stop at x + g2",
    "x0": "slider initial position",
    "xdot0": "slider initial velocity",
    "a2": "a² = EI/(Aρ)",
    "M": "number of beam unknowns (h = 1/M)",
    "T": "simulated time",
    "dt": "time step",
    "alpha": "HHT α in [−1/3, 0]",
    "scheme": "contact/slider scheme",
    "forcing": "support-motion variant (NOTES §3)",
    "output_dt": "recording interval (a multiple of dt)",
}


def history_line(argv: list[str]) -> str:
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    return f"{stamp}: python -m sweep {' '.join(argv)}"


def add_simulate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="one run: netCDF of the signals and the four-panel figure")
    for name, default in params.MODEL_DEFAULTS.items():
        p.add_argument(
            f"--{name}", type=float, default=default, help=f"{_HELP[name]} [{default:g}]"
        )
    for name, default in params.NUMERICS_DEFAULTS.items():
        if name in ("scheme", "forcing"):
            choices = params.SCHEMES if name == "scheme" else params.FORCINGS
            p.add_argument(f"--{name}", choices=sorted(choices), default=default,
                           help=f"{_HELP[name]} [{default}]")  # fmt: skip
        else:
            kind = int if name == "M" else float
            p.add_argument(
                f"--{name}", type=kind, default=default, help=f"{_HELP[name]} [{default}]"
            )
    p.add_argument("--snapshots", action="store_true", help="also record the whole beam u(y,t)")
    p.add_argument("--out", default="run.nc", help="netCDF4 file to write [run.nc]")
    p.add_argument("--plot", default=None, help="PNG/SVG of the four panels (optional)")


def run_simulate(args: argparse.Namespace, argv: list[str]) -> int:
    from sweep.io import check_writable, write_netcdf
    from sweep.plot import run_figure
    from sweep.simulate import simulate

    out = check_writable(args.out, "--out")
    plot = check_writable(args.plot, "--plot") if args.plot else None
    kwargs = {
        name: getattr(args, name) for name in (*params.MODEL_DEFAULTS, *params.NUMERICS_DEFAULTS)
    }
    start = time.perf_counter()
    ds = simulate(**kwargs, snapshots=args.snapshots)
    elapsed = time.perf_counter() - start
    ds.attrs["history"] = history_line(argv)
    write_netcdf(ds, out)
    print(f"wrote {out} ({ds.attrs['steps']} steps in {elapsed:.2f} s, "
          f"{int(ds['n_impacts'])} impacts)")  # fmt: skip
    if plot:
        run_figure(ds, plot)
        print(f"wrote {plot}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="python -m sweep", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    add_simulate(sub)
    args = parser.parse_args(argv)
    try:
        if args.command == "simulate":
            return run_simulate(args, argv)
    except ValueError as err:
        parser.exit(2, f"error: {err}\n")
    return 1
