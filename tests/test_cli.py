"""``python -m sweep simulate`` writes the netCDF and the figure, and refuses bad input."""

import subprocess
import sys

import numpy as np
import xarray as xr

import sweep
from sweep.cli import main


def test_simulate_command_writes_netcdf_and_figure(tmp_path, warm_simulate):
    out, png = tmp_path / "run.nc", tmp_path / "run.png"
    args = "simulate --omega 12 --E 0.2 --m 2 --kappa 1e5 --d 0.001 --T 0.5 --dt 1e-4".split()
    code = main([*args, "--out", str(out), "--plot", str(png)])
    assert code == 0
    assert png.stat().st_size > 10_000
    with xr.open_dataset(out) as ds:
        assert ds.attrs["omega"] == 12.0 and ds.attrs["m"] == 2.0 and ds.attrs["kappa"] == 1e5
        assert "python -m sweep simulate" in ds.attrs["history"]
        assert ds.tip.attrs["units"] == "1"
        same = sweep.simulate(omega=12, E=0.2, m=2, kappa=1e5, d=0.001, T=0.5, dt=1e-4)
        assert (ds.tip.values == same.tip.values).all()
        assert ds.tip.encoding.get("zlib")


def test_bad_input_exits_2_with_the_parameter_named(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "sweep", "simulate", "--kappa", "-3", "--out", tmp_path / "x.nc"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert "kappa must be > 0, got -3.0" in proc.stderr
    assert not (tmp_path / "x.nc").exists()


def test_unwritable_out_is_refused_before_running(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "sweep", "simulate", "--out", str(tmp_path / "no" / "x.nc")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert "--out must be in an existing folder" in proc.stderr


def test_files_read_everywhere_with_their_provenance(tmp_path):
    """ncdump (netCDF-C) and xarray read a run's file and a continuation sweep's file; both
    say what made them, when, and with which versions; coordinates have no fill value."""
    import shutil
    import subprocess

    import xarray as xr

    import sweep
    from sweep.io import write_netcdf

    run = tmp_path / "run.nc"
    write_netcdf(sweep.simulate(T=0.01, dt=1e-4, output_dt=1e-3), run)
    maps = tmp_path / "maps.nc"
    numerics = {"transient_periods": 1, "record_periods": 2, "samples_per_period": 8,
                "max_order": 2}  # fmt: skip
    sweep.run({"omega": [40.0, 50.0]}, numerics=numerics, store=maps,
              continuation={"axis": "omega"}, progress=False).close()  # fmt: skip
    for path in (run, maps):
        with xr.open_dataset(path) as ds:
            for name in ("python_version", "numpy_version", "numba_version", "xarray_version",
                         "netCDF4_version", "dask_version", "date_created", "history"):  # fmt: skip
                assert ds.attrs[name], name
            for coord in ds.coords:
                assert (
                    "_FillValue" not in ds[coord].encoding
                    or ds[coord].encoding["_FillValue"] is None
                ), coord
        if shutil.which("ncdump"):
            header = subprocess.run(["ncdump", "-h", str(path)], capture_output=True, text=True)
            assert header.returncode == 0, header.stderr
            assert ":date_created = " in header.stdout and ":numba_version = " in header.stdout
            assert "\t\ttime:_FillValue" not in header.stdout  # the coordinate's
    with xr.open_dataset(run) as ds:
        assert "sweep.simulate(omega=10.0, E=0.2," in ds.attrs["history"]
    with xr.open_dataset(maps) as ds:
        assert "sweep.run(grid={'omega': [40.0, 50.0]}, numerics={" in ds.attrs["history"]
        assert "continuation={'axis': 'omega'}" in ds.attrs["history"]


def test_run_figure_of_a_long_run_shows_the_tip_over_the_stops_and_a_window(warm_simulate):
    """The issue's 14.4 s run (ω = 40: 92 drive periods): the tip is drawn over the stops,
    and the detail panel is the last 3 drive periods; a short run keeps the impact detail."""
    from sweep.plot import run_figure

    ds = warm_simulate(omega=40.0, m=0.1, kappa=1e4, d=0.01, T=14.4, dt=9.47e-05, energy=False)
    fig = run_figure(ds)
    whole, detail = fig.axes[0], fig.axes[2]
    order = {line.get_label(): line.get_zorder() for line in whole.get_lines()}
    assert order["tip u(0,t)"] > max(order["upper stop x + g2"], order["lower stop x − g1"])
    assert whole.get_title() == "tip and stops (91.7 drive periods)"
    assert detail.get_title() == "last 3 drive periods"
    shown = detail.get_lines()[-1].get_xdata()
    period = 2 * np.pi / 40.0
    assert shown[-1] == ds.time.values[-1]
    assert 3 * period <= shown[-1] - shown[0] < 3 * period + float(ds.attrs["output_dt"])
    short = run_figure(warm_simulate(omega=12.0, kappa=1e5, d=0.001, T=0.5, dt=1e-5))
    assert short.axes[2].get_title() == "detail at the largest contact force"
