"""Command line: ``python -m sweep run [grid.toml]`` (a sweep) and ``simulate`` (one run)."""

from __future__ import annotations

import argparse
import sys
import time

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


def add_simulate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="one run: netCDF of the signals and the four-panel figure")
    for name, default in params.MODEL_DEFAULTS.items():
        p.add_argument(
            f"--{name}", type=float, default=default, help=f"{_HELP[name]} [{default:g}]"
        )
    for name, default in params.NUMERICS_DEFAULTS.items():
        if name in ("scheme", "forcing"):
            choices = params.SCHEMES if name == "scheme" else params.FORCINGS
            p.add_argument(
                f"--{name}",
                choices=sorted(choices),
                default=default,
                help=f"{_HELP[name]} [{default}]",
            )
        else:
            kind = int if name == "M" else float
            p.add_argument(
                f"--{name}", type=kind, default=default, help=f"{_HELP[name]} [{default}]"
            )
    p.add_argument("--snapshots", action="store_true", help="also record the whole beam u(y,t)")
    p.add_argument("--out", default="run.nc", help="netCDF4 file to write [run.nc]")
    p.add_argument("--plot", default=None, help="PNG/SVG of the four panels (optional)")


def run_simulate(args: argparse.Namespace, argv: list[str]) -> int:
    from sweep.io import check_writable, history_line, write_netcdf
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
    print(
        f"wrote {out} ({ds.attrs['steps']} steps in {elapsed:.2f} s, "
        f"{int(ds['n_impacts'])} impacts)"
    )
    if plot:
        run_figure(ds, plot)
        print(f"wrote {plot}")
    return 0


# The main job: a few hundred points over the paper's ranges, under two minutes on 2 cores.
DEFAULT_GRID = {
    "omega": {"start": 5.0, "stop": 120.0, "num": 47},
    "m": [0.1, 1.0, 10.0],
    "kappa": [1e4, 1e5],
    "d": [0.001, 0.01],
}
DEFAULT_FIXED = {"E": 0.2}
DEFAULT_NUMERICS = {"dt": 1e-4, "transient_periods": 20, "record_periods": 40}
# Two whole ω-lines per task: six tasks of equal cost (three per worker on two cores), each
# with enough short points beside its two longest (ω = 5) to keep the kernel's lanes busy
DEFAULT_CHUNK_SIZE = 2 * 47


def add_run(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="a sweep over an (omega, m, kappa, d) grid into netCDF maps")
    p.add_argument(
        "grid",
        nargs="?",
        default=None,
        help="TOML file: [grid], [fixed], [numerics]; default: the built-in grid",
    )
    p.add_argument("--out", default="maps.nc", help="netCDF4 store [maps.nc]")
    p.add_argument("--scheduler", default=None, help="dask.distributed scheduler address")
    p.add_argument(
        "--chunk-size",
        type=int,
        default=None,
        help=f"grid points per task [64; {DEFAULT_CHUNK_SIZE} for the built-in grid]",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="do not draw the maps")
    p.add_argument("--overwrite", action="store_true", help="replace a store of another sweep")


def run_sweep(args: argparse.Namespace, argv: list[str]) -> int:
    import logging

    import distributed  # noqa: F401  (its import sets its loggers' levels: quiet them after)

    from sweep.engine import run
    from sweep.grid import load_toml

    logging.basicConfig(level=logging.INFO, format="%(message)s")
    for name in list(logging.root.manager.loggerDict):
        if name.startswith("distributed"):
            logging.getLogger(name).setLevel(logging.WARNING)
    if args.grid is None:
        grid, fixed, numerics = DEFAULT_GRID, DEFAULT_FIXED, DEFAULT_NUMERICS
        chunk_size = args.chunk_size or DEFAULT_CHUNK_SIZE
    else:
        grid, fixed, numerics = load_toml(args.grid)
        chunk_size = args.chunk_size or 64
    ds = run(
        grid,
        fixed,
        numerics,
        store=args.out,
        chunk_size=chunk_size,
        scheduler=args.scheduler,
        progress=not args.no_progress,
        overwrite=args.overwrite,
        argv=argv,
    )
    print(f"wrote {args.out} ({int(ds['status'].size)} grid points)")
    if not args.no_figures:
        from sweep.maps_plot import default_figures

        for path in default_figures(ds, args.out):
            print(f"wrote {path}")
    ds.close()
    return 0


def parse_sel(items: list[str]) -> dict:
    """``["m=0.1", "d=0"]`` → {"m": 0.1, "d": 0.0}, refusing anything else clearly."""
    sel = {}
    for item in items:
        name, eq, value = item.partition("=")
        if not eq:
            raise ValueError(f"--sel takes name=value pairs (e.g. m=0.1), got {item!r}")
        try:
            sel[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"--sel {name.strip()} must be a number, got {value!r}") from None
    return sel


def add_plot(sub: argparse._SubParsersAction) -> None:
    from sweep.maps_plot import PLOTS

    p = sub.add_parser("plot", help="draw the maps of a sweep's netCDF file")
    p.add_argument("store", help="netCDF file written by `python -m sweep run`")
    p.add_argument("--out", default=None, help="folder for the figures [next to the store]")
    p.add_argument(
        "--kind", nargs="+", default=list(PLOTS), choices=sorted(PLOTS), help="which plots [all]"
    )
    p.add_argument(
        "--sel",
        nargs="+",
        default=[],
        metavar="NAME=VALUE",
        help="grid values to select, e.g. --sel m=0.1 d=0",
    )
    p.add_argument(
        "--y",
        default=None,
        choices=["m", "kappa", "d"],
        help="second axis of the 2-D maps and lines of the response curves",
    )
    p.add_argument("--svg", action="store_true", help="write SVG instead of PNG")


def run_plot(args: argparse.Namespace) -> int:
    from pathlib import Path

    import xarray as xr

    from sweep.maps_plot import PLOTS, select

    store = Path(args.store)
    if not store.is_file():
        raise ValueError(f"store must be an existing netCDF file, got {str(store)!r}")
    out_dir = Path(args.out) if args.out else store.parent
    out_dir.mkdir(parents=True, exist_ok=True)
    sel = parse_sel(args.sel)
    fmt = "svg" if args.svg else "png"
    with xr.open_dataset(store) as ds:
        if "tip_amplitude" not in ds:
            raise ValueError(f"store {str(store)!r} is not a sweep's maps (no tip_amplitude)")
        select(ds, sel)  # refuse a bad selection before drawing anything
        for kind in args.kind:
            path = out_dir / f"{store.stem}_{kind}.{fmt}"
            kwargs = {"y": args.y} if kind not in ("spectral", "orbit", "response") else {}
            if kind == "response":
                kwargs = {"by": args.y}
            PLOTS[kind](ds, sel=sel, path=path, **kwargs)
            print(f"wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="python -m sweep", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    add_run(sub)
    add_simulate(sub)
    add_plot(sub)
    args = parser.parse_args(argv)
    try:
        if args.command == "simulate":
            return run_simulate(args, argv)
        if args.command == "run":
            return run_sweep(args, argv)
        if args.command == "plot":
            return run_plot(args)
    except ValueError as err:
        parser.exit(2, f"error: {err}\n")
    return 1
