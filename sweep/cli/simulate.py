"""``python -m sweep simulate``: one run into a netCDF file and its four-panel figure."""

from __future__ import annotations

import argparse
import time
from typing import TYPE_CHECKING

from sweep import params
from sweep.cli.options import (
    OPTION_HELP,
    add_limit_option,
    option,
    parse_limits,
    parse_pairs,
    parse_sel,
    path_exists,
)

if TYPE_CHECKING:  # for the annotations only
    import xarray as xr


def add_simulate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="one run: netCDF of the signals and the four-panel figure")
    # default None: a value given with --from is refused (the point's come from the file)
    for name, default in params.MODEL_DEFAULTS.items():
        option(p, name, type=float, default=None, help=f"{OPTION_HELP[name]} [{default:g}]")
    for name, default in params.RUN_NUMERICS_DEFAULTS.items():
        if name in ("scheme", "forcing"):
            choices = params.SCHEMES if name == "scheme" else params.FORCINGS
            option(
                p,
                name,
                choices=sorted(choices),
                default=None,
                help=f"{OPTION_HELP[name]} [{default}]",
            )
        else:
            kind = int if name == "M" else float
            option(p, name, type=kind, default=None, help=f"{OPTION_HELP[name]} [{default}]")
    p.add_argument(
        "--lyapunov-count",
        type=int,
        default=None,
        metavar="N",
        help="also compute the N largest Lyapunov exponents over the run (monolithic scheme; "
        "up to 3M + 4) [0]",
    )
    p.add_argument(
        "--initial-state",
        default=None,
        metavar="FILE",
        help="start from the final state in FILE: a simulate run's file (with the same omega, "
        "E and dt the run goes on from it), or a sweep's file, one point of it (--initial-point), "
        "restarted at drive phase 0; --M defaults to the file's",
    )
    p.add_argument(
        "--initial-point",
        nargs="+",
        default=[],
        metavar="NAME=VALUE",
        help="with --initial-state of a sweep of several points: the point whose final state "
        "starts the run, by its axis values, e.g. --initial-point omega=61 m=0.1 (and "
        "direction=up in a continuation)",
    )
    p.add_argument(
        "--from",
        dest="source",
        default=None,
        metavar="MAPS.nc",
        help="rerun a point of this sweep file with its own time step, windows and start",
    )
    p.add_argument(
        "--at",
        nargs="+",
        default=[],
        metavar="NAME=VALUE",
        help="with --from: the point's axis values, e.g. --at omega=61 m=0.1",
    )
    p.add_argument(
        "--direction", default=None, help="with --from on a continuation sweep: up or down"
    )
    p.add_argument("--snapshots", action="store_true", help="also record the whole beam u(y,t)")
    p.add_argument(
        "--energy",
        action="store_true",
        help=(
            "also record the energy terms and the work balance (numerics §2; about half the speed)"
        ),
    )
    p.add_argument("--out", default="run.nc", help="netCDF4 file to write [run.nc]")
    p.add_argument(
        "--overwrite", action="store_true", help="replace a sweep's store given as --out"
    )
    p.add_argument("--plot", default=None, help="PNG/SVG of the four panels (optional)")
    add_limit_option(p)


def check_run_output(path, option: str, overwrite: bool) -> None:
    """simulate writes one run's file, by the rules ``run`` keeps for its store: never onto
    something that is not a regular file (a FIFO, a device: the write would replace the
    node), and onto a sweep's store or beside its parts folder only with --overwrite (it
    would replace the sweep with one run)."""
    from sweep.store import finished_store, parts_of

    if path is None:
        return
    if path.exists() and not path.is_file():
        raise ValueError(
            f"{option} {str(path)!r} exists and is not a regular file (a FIFO, socket or "
            "device); choose a file path"
        )
    if overwrite:
        return
    if path.is_file() and _is_sweep_store(path):
        raise ValueError(
            f"{option} {str(path)!r} is a sweep's store (spec hash {finished_store(path)[0]}); "
            "a run would replace it: choose another file, or pass --overwrite"
        )
    if path_exists(parts_of(path)):
        raise ValueError(
            f"{option} {str(path)!r} has a sweep's parts folder beside it "
            f"({str(parts_of(path))!r}: an unfinished sweep); choose another file, or pass "
            "--overwrite"
        )


def _is_sweep_store(path) -> bool:
    """A sweep's store has its spec; a point's run (simulate --from) has only the spec hash
    of its sweep, and was refused as a store when written again."""
    import netCDF4

    try:
        with netCDF4.Dataset(path) as nc:
            return {"spec", "spec_hash"} <= set(nc.ncattrs())
    except (OSError, RuntimeError, ValueError):
        return False


def check_figure_path(path) -> None:
    """Refuse a --plot path whose suffix matplotlib cannot write, before the run: it was
    refused after the run and its file were done, or, without a suffix, written as PNG
    under another name than the one printed."""
    from matplotlib.backend_bases import FigureCanvasBase

    formats = FigureCanvasBase.get_supported_filetypes()
    suffix = path.suffix[1:].lower()
    if suffix not in formats:
        got = f"the suffix {path.suffix!r}" if suffix else "no suffix"
        raise ValueError(
            f"--plot {str(path)!r} has {got}: it must name an image format, one of "
            f"{', '.join('.' + f for f in sorted(formats))}"
        )


def run_simulate(args: argparse.Namespace, argv: list[str]) -> int:
    from sweep.figures import run_figure
    from sweep.store import check_writable, history_line, write_netcdf, writing

    out = check_writable(args.out, "--out")
    plot = check_writable(args.plot, "--plot") if args.plot else None
    if plot is not None:
        check_figure_path(plot)
    for path, flag in ((out, "--out"), (plot, "--plot")):
        check_run_output(path, flag, args.overwrite)
    names = (*params.MODEL_DEFAULTS, *params.RUN_NUMERICS_DEFAULTS)
    given = {name: getattr(args, name) for name in names if getattr(args, name) is not None}
    if args.lyapunov_count is not None:
        given["lyapunov_count"] = args.lyapunov_count
    if args.initial_point and args.initial_state is None:
        raise ValueError(
            "--initial-point chooses the point of a sweep file given as --initial-state: give "
            "--initial-state FILE"
        )
    start = time.perf_counter()
    ds = _point_run(args, given) if args.source is not None else _run(args, given, names)
    elapsed = time.perf_counter() - start
    ds.attrs["history"] = history_line(argv)
    with writing(out):
        write_netcdf(ds, out)
    args.written.append(out)
    print(
        f"wrote {out} ({ds.attrs['steps']} steps in {elapsed:.2f} s, "
        f"{int(ds['n_impacts'])} impacts)"
    )
    if plot:
        with writing(plot):
            run_figure(ds, plot)
        args.written.append(plot)
        print(f"wrote {plot}")
    return 0


def _point_run(args: argparse.Namespace, given: dict):
    """``simulate --from FILE --at …``: one point of a sweep file, rerun as it ran there."""
    from sweep.single_run import point

    if given:
        raise ValueError(
            f"--{sorted(given)[0].replace('_', '-')} cannot be combined with --from: the "
            "point's parameters and numerics come from the sweep file; choose the point "
            "with --at NAME=VALUE"
        )
    if args.snapshots or args.energy:
        raise ValueError("--snapshots and --energy cannot be combined with --from")
    if args.initial_state is not None:
        raise ValueError(
            "--initial-state cannot be combined with --from: the point starts as it did in "
            "its sweep"
        )
    at = parse_pairs("--at", args.at, "omega=61")
    return point(args.source, direction=args.direction, **at)


def _run(args: argparse.Namespace, given: dict, names: tuple):
    """``simulate`` with the options given (the defaults for the others), at rest or from
    ``--initial-state``."""
    from sweep.single_run import simulate

    if args.at or args.direction is not None:
        raise ValueError("--at and --direction choose a point of a sweep file: give --from")
    state = None
    if args.initial_state is not None:
        clash = [name for name in ("x0", "xdot0", "u0", "v0") if name in given]
        if clash:
            raise ValueError(
                f"--{clash[0]} cannot be combined with --initial-state: the slider and the "
                "beam start from the file's final state"
            )
        state = initial_state_file(args.initial_state, args.initial_point)
        given.setdefault("M", state.sizes["node"])  # another M is refused: the file's
    defaults = {**params.MODEL_DEFAULTS, **params.RUN_NUMERICS_DEFAULTS}
    kwargs = {name: given.get(name, defaults[name]) for name in names}
    try:
        ds = simulate(
            **kwargs,
            snapshots=args.snapshots,
            energy=args.energy,
            limits=parse_limits(args.limit),
            initial_state=state,
            lyapunov_count=given.get("lyapunov_count", 0),
        )
    except ValueError as err:  # the state refused (single_run.state.read_start): name the file
        if state is not None and str(err).startswith("initial_state"):
            raise ValueError(f"--initial-state {args.initial_state!r}: {err}") from None
        raise
    return ds


# what --initial-state takes, for its messages
STATE_FILES = (
    "give the netCDF file of a `python -m sweep simulate` run or of a `python -m sweep run` "
    "sweep (its final state)"
)


def initial_state_file(value: str, items: list[str]) -> xr.Dataset:
    """The state ``--initial-state FILE`` names, read into memory: a run's final state (with
    the attributes that say whether the run can go on from it), or the final state of one
    point of a sweep file, which ``--initial-point`` (``items``) chooses where the sweep has
    several. ValueError naming the option, the value and what is allowed otherwise."""
    from pathlib import Path

    from sweep.single_run import CLOCK
    from sweep.store import locate, open_netcdf, sweep_spec
    from sweep.variables import CORE, FORCE

    path = Path(value)
    name = f"--initial-state {value!r}"
    if not path_exists(path) or not path.is_file():
        raise ValueError(f"{name} is not an existing file: {STATE_FILES}")
    try:
        ds = open_netcdf(path, f"{name} is not a readable netCDF file")
    except ValueError as err:
        raise ValueError(f"{err}; {STATE_FILES}") from None
    with ds:
        if "spec" in ds.attrs:  # a sweep's file: one of its points
            try:
                spec = sweep_spec(ds, path)
            except ValueError as err:
                raise ValueError(f"{name}: {err}") from None
            sel = parse_sel(items) if items else {}
            direction = sel.pop("direction", None)
            try:
                index = locate(spec, sel, direction)
            except ValueError as err:
                if items:
                    raise ValueError(f"--initial-point: {err}") from None
                raise ValueError(
                    f"{name} is a sweep of {spec.n_points} points: name the one whose final "
                    f"state starts the run with --initial-point NAME=VALUE … ({err})"
                ) from None
            names = [*CORE, FORCE]
            where = {dim: index[dim] for dim in spec.dims}
        else:
            if items:
                raise ValueError(
                    f"--initial-point chooses a point of a sweep file; {name} is not one (a "
                    "run's file has one final state): leave --initial-point out"
                )
            names = [*CORE, FORCE, *CLOCK]
            missing = [n for n in names if n not in ds]
            if missing:
                raise ValueError(
                    f"{name} is neither a run's nor a sweep's file of this package: it lacks "
                    f"{', '.join(missing)}; {STATE_FILES}"
                )
            where = {}
        try:
            return ds[names].isel(where).load()
        except Exception as err:  # noqa: BLE001 (a damaged variable raises many types)
            raise ValueError(
                f"{name} cannot be read ({type(err).__name__}: {err}); {STATE_FILES}"
            ) from None
