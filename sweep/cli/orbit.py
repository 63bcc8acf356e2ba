"""``python -m sweep orbit``: one periodic orbit (``sweep.find_orbit``) or, with ``--axis``
and ``--to``, its branch (``sweep.continue_orbit``), from the defaults, a sweep file's point
(``--from maps.nc --at omega=70 …``) or a branch file's period doubling
(``--from-bifurcation branch.nc --point K``), written as netCDF (``--out``) and, for a branch,
drawn (``--plot``, with ``--over maps.nc`` the sweep's points on top)."""

from __future__ import annotations

import argparse
import math
import time

from sweep.cli.options import parse_pairs
from sweep.cli.simulate import check_run_output


def add_orbit(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("orbit", help="a periodic orbit by Newton, or its branch by continuation")
    p.add_argument(
        "--at",
        nargs="+",
        default=[],
        metavar="NAME=VALUE",
        help="model parameters of the start, e.g. --at omega=70 m=1 kappa=3e3 "
        "(with --from: the sweep point's axis values)",
    )
    p.add_argument(
        "--from",
        dest="source",
        default=None,
        help="a sweep file: the start is its point --at, from its final state, "
        "with the sweep's numerics and fixed parameters",
    )
    p.add_argument(
        "--direction", default=None, help="with --from on a continuation sweep: up or down"
    )
    p.add_argument(
        "--every",
        action="store_true",
        help="with --from: every settled periodic point of the sweep file, on its grid",
    )
    p.add_argument(
        "--axis",
        default=None,
        help="continue along this parameter (omega, E, m, "
        "kappa, d, g1, g2, a2, F_r, c_r, k_r, c_s); without it, one orbit",
    )
    p.add_argument("--to", type=float, default=None, help="with --axis: where the branch ends")
    p.add_argument(
        "--period",
        type=int,
        default=None,
        help="the orbit's period [with --from: the sweep point's; else found]",
    )
    p.add_argument("--max-points", type=int, default=400, help="a branch's points at most [400]")
    p.add_argument(
        "--numerics",
        nargs="+",
        default=[],
        metavar="NAME=VALUE",
        help="the sweep's numerics, e.g. --numerics dt=5e-5 M=25",
    )
    p.add_argument(
        "--from-bifurcation",
        default=None,
        help="a branch file: continue the period-2n branch born at its --point",
    )
    p.add_argument("--point", type=int, default=None, help="with --from-bifurcation: the index")
    p.add_argument("--out", default="orbit.nc", help="netCDF4 file to write [orbit.nc]")
    p.add_argument("--plot", default=None, help="PNG/SVG of the branch (with --axis)")
    p.add_argument("--over", default=None, help="with --plot: a sweep file drawn on top")
    p.add_argument("--overwrite", action="store_true", help="replace --out and --plot")


def run_orbit(args: argparse.Namespace, argv: list[str]) -> int:
    import xarray as xr

    from sweep.figures import branch_figure
    from sweep.orbits import continue_orbit, find_orbit
    from sweep.store import check_writable, history_line, write_netcdf, writing

    out = check_writable(args.out, "--out")
    plot = check_writable(args.plot, "--plot") if args.plot else None
    for path, flag in ((out, "--out"), (plot, "--plot")):
        check_run_output(path, flag, args.overwrite)
    if (args.axis is None) != (args.to is None):
        raise ValueError("--axis and --to go together: the branch's parameter and its end")
    if plot is not None and args.axis is None:
        raise ValueError("--plot draws a branch: give --axis and --to")
    began = time.perf_counter()
    if args.every:
        return _every(args, argv, out, began)
    start, numerics, state, period = _start(args)
    if args.axis is None:
        ds = find_orbit(start, period=period, initial_state=state, numerics=numerics)
        what = f"orbit: {ds.orbit_status.attrs['flag_meanings'].split()[int(ds.orbit_status)]}"
    else:
        source = xr.load_dataset(args.from_bifurcation) if args.from_bifurcation else None
        ds = continue_orbit(
            start,
            args.axis,
            args.to,
            period=period,
            numerics=numerics,
            initial_state=state,
            max_points=args.max_points,
            from_bifurcation=source,
            point=args.point,
        )
        what = f"{ds.sizes['point']} points, {ds.attrs['termination']}"
    ds.attrs["history"] = history_line(argv)
    with writing(out):
        write_netcdf(ds, out)
    args.written.append(out)
    print(f"wrote {out} ({what}; {time.perf_counter() - began:.1f} s)")
    if plot is not None:
        over = xr.load_dataset(args.over) if args.over else None
        with writing(plot):
            branch_figure(ds, plot, sweep=over)
        args.written.append(plot)
        print(f"wrote {plot}")
    return 0


def _start(args: argparse.Namespace):
    """(model parameters, numerics, initial state, period) of the command's start: from a
    sweep file, its point's stored period unless ``--period`` is given (said on stdout)."""
    at = parse_pairs("--at", args.at, "omega=70")
    numerics = {
        k: (int(v) if k in ("M", "samples_per_period") else v)
        for k, v in parse_pairs("--numerics", args.numerics, "dt=5e-5").items()
    }
    if args.from_bifurcation is not None:
        if args.source is not None or at:
            raise ValueError(
                "--from-bifurcation starts from the branch file's point: "
                "--from and --at cannot be combined with it"
            )
        return None, numerics, None, args.period
    if args.source is None:
        if args.direction is not None:
            raise ValueError("--direction chooses a point of a sweep file: give --from")
        return at, numerics, None, args.period
    from sweep.store import locate, open_sweep
    from sweep.variables import CORE, FORCE

    ds, spec = open_sweep(args.source)
    with ds:
        where = locate(spec, at, args.direction)
        state = ds[[*CORE, FORCE]].isel(where).load()
        value = float(ds["period"].isel(where)) if "period" in ds else 0.0
        stored = int(value) if math.isfinite(value) else 0
    model = {**spec.fixed, **{name: float(v[where[name]]) for name, v in spec.axes.items()}}
    keep = ("dt", "M", "alpha", "samples_per_period", "max_contact_resolution")
    period = args.period
    if period is None and stored >= 1:
        period = stored
        print(f"period {stored}: the sweep point's (--period overrides it)")
    elif period is None:
        print("the sweep point has no period (not settled): periods 1 … period_max are tried")
    elif stored >= 1 and stored != period:
        print(f"period {period} (--period), where the sweep point's is {stored}")
    return model, {**{k: getattr(spec.numerics, k) for k in keep}, **numerics}, state, period


def _every(args: argparse.Namespace, argv: list[str], out, began: float) -> int:
    """``orbit --from maps.nc --every``: ``sweep.find_orbits`` of the whole file."""
    from sweep.orbits import find_orbits
    from sweep.store import history_line, write_netcdf, writing

    if args.source is None:
        raise ValueError("--every corrects the periodic points of a sweep file: give --from")
    clash = [
        f
        for f, v in (
            ("--at", args.at),
            ("--axis", args.axis),
            ("--plot", args.plot),
            ("--from-bifurcation", args.from_bifurcation),
        )
        if v
    ]
    if clash:
        raise ValueError(f"--every takes the whole file: {clash[0]} cannot be combined with it")
    ds = find_orbits(args.source)
    ds.attrs["history"] = history_line(argv)
    with writing(out):
        write_netcdf(ds, out)
    args.written.append(out)
    found = int((ds.orbit_status == 0).sum())
    print(f"wrote {out} ({found} orbits; {time.perf_counter() - began:.1f} s)")
    return 0
