"""Command line: ``python -m sweep run [grid.toml]`` (a sweep) and ``simulate`` (one run)."""

from __future__ import annotations

import argparse
import re
import sys
import time
from typing import TYPE_CHECKING

from sweep import params
from sweep.errors import SweepError
from sweep.io import writing

if TYPE_CHECKING:  # for the annotations only
    import xarray as xr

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
    "u0": "initial tip displacement (beam in its first mode shape)",
    "v0": "initial tip velocity (beam in its first mode shape)",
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


def add_simulate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="one run: netCDF of the signals and the four-panel figure")
    # default None: a value given with --from is refused (the point's come from the file)
    for name, default in params.MODEL_DEFAULTS.items():
        option(p, name, type=float, default=None, help=f"{_HELP[name]} [{default:g}]")
    for name, default in params.RUN_NUMERICS_DEFAULTS.items():
        if name in ("scheme", "forcing"):
            choices = params.SCHEMES if name == "scheme" else params.FORCINGS
            option(
                p, name, choices=sorted(choices), default=None, help=f"{_HELP[name]} [{default}]"
            )
        else:
            kind = int if name == "M" else float
            option(p, name, type=kind, default=None, help=f"{_HELP[name]} [{default}]")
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


def add_limit_option(p: argparse.ArgumentParser) -> None:
    from sweep.limits import LIMITS_DEFAULTS

    p.add_argument(
        "--limit",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="raise a limit checked before any work (repeatable; inf for none): "
        + ", ".join(f"{k} [{v:.3g}]" for k, v in LIMITS_DEFAULTS.items()),
    )


def parse_limits(items: list[str]) -> dict:
    """``["max_points=2e9"]`` → {"max_points": 2e9} (sweep.limits validates the values)."""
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


def check_run_output(path, option: str, overwrite: bool) -> None:
    """simulate writes one run's file, by the rules ``run`` keeps for its store: never onto
    something that is not a regular file (a FIFO, a device: the write would replace the
    node), and onto a sweep's store or beside its parts folder only with --overwrite (it
    would replace the sweep with one run)."""
    from sweep.engine import finished_store
    from sweep.parts import parts_of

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
    if _exists(parts_of(path)):
        raise ValueError(
            f"{option} {str(path)!r} has a sweep's parts folder beside it "
            f"({str(parts_of(path))!r}: an unfinished sweep); choose another file, or pass "
            "--overwrite"
        )


def _is_sweep_store(path) -> bool:
    """A sweep's store has its spec; a point's run (simulate --from) has only the spec hash
    of its sweep, and was refused as a store when written again (issue 19)."""
    import netCDF4

    try:
        with netCDF4.Dataset(path) as nc:
            return {"spec", "spec_hash"} <= set(nc.ncattrs())
    except (OSError, RuntimeError, ValueError):
        return False


def _exists(path) -> bool:
    """Path.exists, False for a name too long to exist (OSError ENAMETOOLONG from a stat)."""
    try:
        return path.exists()
    except OSError:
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
    from sweep.io import check_writable, history_line, write_netcdf
    from sweep.plot import run_figure
    from sweep.simulate import simulate

    out = check_writable(args.out, "--out")
    plot = check_writable(args.plot, "--plot") if args.plot else None
    if plot is not None:
        check_figure_path(plot)
    for path, option in ((out, "--out"), (plot, "--plot")):
        check_run_output(path, option, args.overwrite)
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
    if args.source is not None:
        from sweep.point import point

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
        ds = point(args.source, direction=args.direction, **at)
    else:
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
        except ValueError as err:  # the state refused (sweep.state.read_start): name the file
            if state is not None and str(err).startswith("initial_state"):
                raise ValueError(f"--initial-state {args.initial_state!r}: {err}") from None
            raise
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

    from sweep.io import open_netcdf
    from sweep.point import locate, sweep_spec
    from sweep.state import CLOCK, CORE, FORCE

    path = Path(value)
    name = f"--initial-state {value!r}"
    if not _exists(path) or not path.is_file():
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
    p = sub.add_parser("run", help="a sweep over a grid of any model parameters into netCDF maps")
    p.add_argument(
        "grid",
        nargs="?",
        default=None,
        help="TOML file: [grid], [fixed], [numerics], [continuation], [limits]; default: the "
        "built-in grid",
    )
    p.add_argument("--out", default="maps.nc", help="netCDF4 store [maps.nc]")
    p.add_argument("--scheduler", default=None, help="dask.distributed scheduler address")
    p.add_argument(
        "--timeout",
        type=float,
        default=10.0,
        help="seconds to wait for the scheduler to answer and for its first worker [10]",
    )
    p.add_argument(
        "--chunk-size",
        type=int,
        default=None,
        help=f"grid points per task [64; {DEFAULT_CHUNK_SIZE} for the built-in grid]",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="do not draw the maps")
    p.add_argument("--overwrite", action="store_true", help="replace a store of another sweep")
    add_limit_option(p)


def run_sweep(args: argparse.Namespace, argv: list[str]) -> int:
    import logging

    import distributed  # noqa: F401  (its import sets its loggers' levels: quiet them after)

    from sweep.engine import run
    from sweep.grid import load_sweep_file

    logging.basicConfig(level=logging.INFO, format="%(message)s")
    for name in list(logging.root.manager.loggerDict):
        if name.startswith("distributed"):
            logging.getLogger(name).setLevel(logging.WARNING)
    if args.grid is None:
        grid, fixed, numerics, limits = DEFAULT_GRID, DEFAULT_FIXED, DEFAULT_NUMERICS, {}
        continuation = None
        default_chunk = DEFAULT_CHUNK_SIZE
    else:
        tables = load_sweep_file(args.grid)
        grid, fixed, numerics, limits = (tables[k] for k in ("grid", "fixed", "numerics", "limits"))
        continuation = tables["continuation"]
        default_chunk = 64
    limits = {**limits, **parse_limits(args.limit)}  # the command line over the file
    if not args.no_figures:
        check_figure_names(args.out)
    ds = run(
        grid,
        fixed,
        numerics,
        store=args.out,
        chunk_size=default_chunk if args.chunk_size is None else args.chunk_size,
        scheduler=args.scheduler,
        progress=not args.no_progress,
        overwrite=args.overwrite,
        argv=argv,
        limits=limits,
        timeout=args.timeout,
        continuation=continuation,
    )
    failed = int(ds.attrs.get("failed_chunks", 0))
    args.written.append(args.out)  # complete: a Ctrl-C in the figures says it is kept
    print(f"wrote {args.out} ({int(ds['status'].size)} grid points)")
    if not args.no_figures:
        from sweep.maps_plot import default_figures

        with writing(args.out):
            for path in default_figures(ds, args.out):
                args.written.append(path)
                print(f"wrote {path}")
    ds.close()
    if failed:
        print(
            f"error: {failed} chunk(s) failed (status task_failed in {args.out}); run the same "
            "command again to retry them",
            file=sys.stderr,
        )
        return EXIT_FAILED_CHUNKS
    return 0


# the longest suffix of the figures the main job draws (maps_plot.default_figures)
FIGURE_SUFFIX = "_resonance.png"


def check_figure_names(store) -> None:
    """Refuse before the sweep a store whose figures' names the file system cannot take:
    the sweep would finish and its figures fail with "File name too long"."""
    from pathlib import Path

    from sweep.io import name_limits, shown_path

    store = Path(store)
    name_max = name_limits(store.parent if str(store.parent) else Path("."))[0]
    size = len(store.stem.encode()) + len(FIGURE_SUFFIX)
    if size > name_max:
        raise ValueError(
            f"--out {shown_path(str(store))}: its figures' names ({store.stem[:20]}…"
            f"{FIGURE_SUFFIX}) would be {size} bytes, beyond this file system's limit of "
            f"{name_max} (NAME_MAX); use a shorter name, or pass --no-figures"
        )


def parse_sel(items: list[str]) -> dict:
    """``["m=0.1", "d=0", "direction=up"]`` → {"m": 0.1, "d": 0.0, "direction": "up"}."""
    labels = [i for i in items if i.partition("=")[0].strip() == "direction"]
    sel = parse_pairs("--sel", [i for i in items if i not in labels], "m=0.1")
    for item in labels:
        sel["direction"] = item.partition("=")[2].strip()
    return sel


def add_plot(sub: argparse._SubParsersAction) -> None:
    from sweep.maps_plot import PLOTS

    p = sub.add_parser("plot", help="draw the maps of a sweep's netCDF file")
    p.add_argument(
        "store",
        help="netCDF file written by `python -m sweep run` (or by `simulate`, for --kind impact)",
    )
    p.add_argument("--out", default=None, help="folder for the figures [next to the store]")
    p.add_argument(
        "--kind",
        nargs="+",
        default=None,
        choices=sorted([*PLOTS, "impact"]),
        help="which plots [all the maps the file has]; impact: the impact map of the point "
        "that --sel names (rerun with sweep.point), or of a simulate run's file",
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
        help="second axis of the 2-D maps and lines of the response curves (any axis but "
        "omega) [the first of m, kappa, d, … with several values]",
    )
    p.add_argument("--svg", action="store_true", help="write SVG instead of PNG")
    p.add_argument(
        "--same-scale",
        action="store_true",
        help="one colour scale across the panels (resonance, spectral, noise, impacts maps)",
    )


# what the impact map of a simulate run's file reads (maps_plot.impact_map)
RUN_FILE_NEEDS = ("time", "impact_time", "impact_stop", "impact_phase", "impact_velocity")
RUN_FILE_ATTRIBUTES = ("omega", "E", "m", "kappa", "d")


def run_plot(args: argparse.Namespace) -> int:
    from pathlib import Path

    from sweep.io import open_netcdf
    from sweep.maps_plot import PLOTS, impact_map, select, unavailable
    from sweep.point import point as sweep_point
    from sweep.point import sweep_spec

    store = Path(args.store)
    if not store.is_file():
        raise ValueError(f"store must be an existing netCDF file, got {str(store)!r}")
    out_dir = Path(args.out) if args.out else store.parent
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"--out must be a folder for the figures, got the file {str(out_dir)!r}")
    with writing(out_dir):
        out_dir.mkdir(parents=True, exist_ok=True)
    sel = parse_sel(args.sel)
    fmt = "svg" if args.svg else "png"
    ds = open_netcdf(store, f"store {str(store)!r} is not a readable netCDF file")

    def draw_impacts(run) -> None:
        path = out_dir / f"{store.stem}_impact.{fmt}"
        impact_map(run, path=path)
        args.written.append(path)
        print(f"wrote {path}")

    with ds, writing(out_dir):
        if "tip_amplitude" not in ds and "impact_time" in ds:  # a simulate run's file
            if (args.kind or []) != ["impact"] or sel:
                raise ValueError(
                    f"store {str(store)!r} is one run (sweep simulate): it has only --kind "
                    "impact, without --sel"
                )
            lacks = [n for n in RUN_FILE_NEEDS if n not in ds]
            lacks += [f"attribute {n}" for n in RUN_FILE_ATTRIBUTES if n not in ds.attrs]
            if lacks:
                raise ValueError(
                    f"store {str(store)!r} is not a complete run file of this package (sweep "
                    f"simulate): it lacks {', '.join(lacks)}; rerun it"
                )
            draw_impacts(ds)
            return 0
        sweep_spec(ds, store)  # another tool's file: refused, naming what it lacks
        select(ds, sel)  # refuse a bad selection before drawing anything
        kinds = args.kind
        if kinds is None:  # every map the file has; the others named, not an error
            kinds = []
            for kind in PLOTS:
                why = unavailable(ds, kind)
                if why:
                    print(f"skipped the {kind} map: {why}")
                else:
                    kinds.append(kind)
        for kind in kinds:
            if kind == "impact":  # one point, rerun: its events are not in the maps
                at = {k: float(v) for k, v in sel.items() if k != "direction"}
                draw_impacts(sweep_point(store, direction=sel.get("direction"), **at))
                continue
            path = out_dir / f"{store.stem}_{kind}.{fmt}"
            kwargs = {"y": args.y} if kind not in ("spectral", "orbit", "response", "basin") else {}
            if kind == "response":
                kwargs = {"by": args.y}
            if args.same_scale and kind in ("resonance", "spectral", "noise", "impacts"):
                kwargs["same_scale"] = True
            PLOTS[kind](ds, sel=sel, path=path, **kwargs)
            args.written.append(path)
            print(f"wrote {path}")
    return 0


# exit statuses: 0 done; 1 could not go on (store, scheduler, a run the kernel stopped);
# 2 input refused; 3 a sweep finished with failed chunks (rerun to retry); 130 Ctrl-C
EXIT_FAILED, EXIT_REFUSED, EXIT_FAILED_CHUNKS, EXIT_INTERRUPTED = 1, 2, 3, 130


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
    its figures were (issue 19). A sweep has said what it keeps (its chunks) already."""
    if args.written:
        names = ", ".join(str(p) for p in args.written)
        return f"; {len(args.written)} file(s) written before it are kept: {names}"
    return "" if args.command == "run" else ": nothing was written"


def build_parser() -> argparse.ArgumentParser:
    """The command line's parser: ``run``, ``simulate`` and ``plot``."""
    parser = Parser(prog="python -m sweep", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    add_run(sub)
    add_simulate(sub)
    add_plot(sub)
    return parser


def _main(argv: list[str]) -> int:
    parser = build_parser()
    args = parser.parse_args(join_negative_values(argv))
    args.written = []  # the files a command has written, for the message of a Ctrl-C
    from sweep.simulate import SimulationError

    try:
        if args.command == "simulate":
            return run_simulate(args, argv)
        if args.command == "run":
            return run_sweep(args, argv)
        if args.command == "plot":
            return run_plot(args)
    except ValueError as err:
        parser.exit(EXIT_REFUSED, f"error: {err}\n")
    except (SweepError, SimulationError) as err:
        parser.exit(EXIT_FAILED, f"error: {err}\n")
    except KeyboardInterrupt:  # a sweep has said what it keeps; the files written are kept
        parser.exit(EXIT_INTERRUPTED, f"interrupted{_written_before(args)}\n")
    return 1
