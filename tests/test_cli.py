"""``python -m sweep simulate`` writes the netCDF and the figure, and refuses bad input."""

import subprocess
import sys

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
