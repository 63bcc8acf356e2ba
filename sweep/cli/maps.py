"""``python -m sweep run`` (a sweep into its netCDF store and figures) and ``plot`` (the
maps of a store)."""

from __future__ import annotations

import argparse
import sys

from sweep.cli.options import EXIT_FAILED_CHUNKS, add_limit_option, parse_limits, parse_sel
from sweep.spec import DEFAULT_CHUNK_SIZE, DEFAULT_FIXED, DEFAULT_GRID, DEFAULT_NUMERICS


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
    from sweep.spec import load_sweep_file
    from sweep.store import writing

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
        from sweep.figures import default_figures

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

    from sweep.store import name_limits, shown_path

    store = Path(store)
    name_max = name_limits(store.parent if str(store.parent) else Path("."))[0]
    size = len(store.stem.encode()) + len(FIGURE_SUFFIX)
    if size > name_max:
        raise ValueError(
            f"--out {shown_path(str(store))}: its figures' names ({store.stem[:20]}…"
            f"{FIGURE_SUFFIX}) would be {size} bytes, beyond this file system's limit of "
            f"{name_max} (NAME_MAX); use a shorter name, or pass --no-figures"
        )


def add_plot(sub: argparse._SubParsersAction) -> None:
    from sweep.figures import MAP_NAMES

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
        choices=sorted([*MAP_NAMES, "impact"]),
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
        "--over",
        default=None,
        help="for a branch file (sweep orbit): a sweep file of the same parameters whose "
        "points are drawn on the branch",
    )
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

    from sweep.figures import PLOTS, impact_map, is_branch_file, select, unavailable
    from sweep.single_run import point as sweep_point
    from sweep.store import open_netcdf, sweep_spec, writing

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
        if is_branch_file(ds):  # sweep orbit's branch
            return _plot_branch(args, ds, out_dir / f"{store.stem}_branch.{fmt}")
        if args.over:
            raise ValueError(
                "--over draws a sweep on a branch: the store must be a branch "
                "file of `python -m sweep orbit --axis ...`"
            )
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


def _plot_branch(args: argparse.Namespace, ds, path) -> int:
    """``plot`` of a branch file (``sweep orbit --axis``), with ``--over``'s sweep on top."""
    from pathlib import Path

    from sweep.figures import branch_figure
    from sweep.store import open_netcdf

    over = None
    if args.over:
        over = open_netcdf(Path(args.over), f"--over {args.over!r} is not a readable netCDF file")
    branch_figure(ds, path, sweep=over)
    args.written.append(path)
    print(f"wrote {path}")
    return 0
