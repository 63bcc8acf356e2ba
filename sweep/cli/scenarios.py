"""The runner behind ``scripts/figure*.py``: one run of the paper's scenarios, its netCDF and
the paper's four panels, with ``--T`` and ``--out`` on the command line."""

from __future__ import annotations

import argparse
from pathlib import Path

from sweep.figures import run_figure
from sweep.single_run import simulate
from sweep.store import write_netcdf


def run_scenario(name: str, description: str, parameters: dict, argv: list[str] | None) -> Path:
    """Simulate ``parameters`` (``sweep.simulate``'s arguments) and write NAME.nc, NAME.png."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument(
        "--T", type=float, default=parameters["T"], help=f"simulated time [{parameters['T']:g}]"
    )
    parser.add_argument("--out", default=".", help="folder for the .nc and .png [.]")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    kw = dict(parameters, T=args.T)
    ds = simulate(**kw)
    ds.attrs["title"] = description
    write_netcdf(ds, out / f"{name}.nc")
    png = out / f"{name}.png"
    run_figure(ds, png)
    print(f"wrote {out / (name + '.nc')} and {png}: {int(ds['n_impacts'])} impacts")
    return png
