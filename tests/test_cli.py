"""``python -m sweep simulate`` writes the netCDF and the figure, and refuses bad input."""

import argparse
import re
import shlex
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import sweep
from sweep.cli.commands import build_parser, main
from sweep.store.files import write_netcdf
from tests.adversary import exits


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
    from sweep.store.files import write_netcdf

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
    """A 14.4 s run (ω = 40: 92 drive periods): the tip is drawn over the stops,
    and the detail panel is the last 3 drive periods; a short run keeps the impact detail."""
    from sweep.figures.run import run_figure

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


# --- options: hyphens, hidden underscore aliases, the README's list -------

ROOT = Path(__file__).resolve().parents[1]
QUICK = ["--T", "0.01", "--dt", "1e-4", "--output-dt", "1e-3"]  # a simulate of 100 steps
# what a refused --initial-state says is allowed
STATE_FILES = (
    "give the netCDF file of a `python -m sweep simulate` run or of a `python -m sweep run` "
    "sweep (its final state)"
)


def subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices


def readme_options() -> dict[str, dict[str, str]]:
    """The option tables of docs/cli.md (the README points there): command → {option: text}."""
    text = (ROOT / "docs" / "cli.md").read_text()
    parts = re.split(r"^### `python -m sweep (\w+)`$", text, flags=re.M)
    return {
        command: dict(re.findall(r"^\| `([^`]+)` \| (.*) \|$", body, flags=re.M))
        for command, body in zip(parts[1::2], parts[2::2], strict=True)
    }


def visible(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [
        a
        for a in parser._actions
        if a.help != argparse.SUPPRESS and not isinstance(a, argparse._HelpAction)
    ]


def test_options_are_hyphenated_with_the_underscore_spelling_a_hidden_alias(capsys):
    for command, parser in subcommands().items():
        for action in parser._actions:
            assert not [f for f in action.option_strings if "_" in f], (command, action)
        shown = parser.format_help()
        assert not re.search(r"--\w+_\w+", shown), (command, re.findall(r"--\w+_\w+", shown))
    parse = build_parser().parse_args
    for spelling in ("--output-dt", "--output_dt", "--output"):  # an abbreviation stays one
        assert parse(["simulate", spelling, "5e-3"]).output_dt == 5e-3
    assert parse(["simulate", "--output_dt=5e-3"]).output_dt == 5e-3
    assert parse(["simulate", "--lyapunov_count", "2", "--lyap", "3"]).lyapunov_count == 3
    plain = parse(["simulate"])
    assert (plain.output_dt, plain.lyapunov_count, plain.initial_point) == (None, None, [])
    run = parse(["run", "--chunk_size", "3", "--no_progress"])
    assert (run.chunk_size, run.no_progress, run.no_figures, run.limit) == (3, True, False, [])
    assert parse(["plot", "maps.nc", "--same_scale"]).same_scale is True
    assert parse(["simulate", "--at", "omega_x=1"]).at == ["omega_x=1"]  # values as they are
    # a bad value is named by the spelling help shows
    code, err = exits(["simulate", "--output_dt", "fast"], capsys)
    assert code == 2 and "argument --output-dt: invalid float value: 'fast'" in err


def test_help_texts_are_the_readme_option_lists():
    readme = readme_options()
    assert sorted(readme) == sorted(subcommands())
    for command, parser in subcommands().items():
        helps = {(a.option_strings or [a.dest])[0]: a.help for a in visible(parser)}
        assert readme[command] == helps, command


def test_output_dt_need_not_be_a_multiple_of_dt(tmp_path):
    """The help said "a multiple of dt"; any output_dt > 0 runs, the step lowered to fit."""
    shown = subcommands()["simulate"].format_help()
    assert "multiple of dt" not in " ".join(shown.split())
    out = tmp_path / "run.nc"
    assert main(["simulate", "--T", "0.01", "--dt", "1e-4", "--output-dt", "2.5e-4",
                 "--out", str(out)]) == 0  # fmt: skip
    with xr.open_dataset(out) as ds:
        assert ds.attrs["output_dt"] == 2.5e-4 and ds.attrs["time_step"] == 2.5e-4 / 3
        assert ds.sizes["time"] == 41


def test_history_is_the_command_as_typed(tmp_path):
    out = tmp_path / "my run.nc"  # a space: unquoted, the history read as two words
    argv = ["simulate", *QUICK, "--x0", "-1e-2", "--out", str(out)]
    assert main(argv) == 0
    with xr.open_dataset(out) as ds:
        history = ds.attrs["history"]
    command = history.split(": ", 1)[1]
    assert command == f"python -m sweep simulate {' '.join(QUICK)} --x0 -1e-2 --out '{out}'"
    assert shlex.split(command)[3:] == argv


def test_simulate_takes_lyapunov_count_and_a_run_file_as_initial_state(tmp_path, warm_simulate):
    first, rest = tmp_path / "first.nc", tmp_path / "rest.nc"
    run = ["--omega", "30", "--E", "0.02", "--T", "0.5", "--dt", "1e-4", "--output-dt", "1e-2"]
    assert main(["simulate", *run, "--out", str(first)]) == 0
    argv = ["simulate", *run, "--initial-state", str(first), "--lyapunov-count", "2"]
    assert main([*argv, "--out", str(rest)]) == 0
    with xr.open_dataset(first) as state:
        state = state.load()
    same = warm_simulate(
        omega=30.0, E=0.02, T=0.5, dt=1e-4, output_dt=1e-2, initial_state=state, lyapunov_count=2
    )
    with xr.open_dataset(rest) as ds:
        assert ds.attrs["start"] == "continued"
        t = float(state.final_time)
        assert ds.attrs["initial_state"] == (
            f"the file {str(first)!r}: the final state of a run, at t = {t!r}"
        )
        assert ds.attrs["x0"] == float(state.final_x)
        np.testing.assert_array_equal(ds.time.values, same.time.values)
        np.testing.assert_array_equal(ds.tip.values, same.tip.values)
        np.testing.assert_array_equal(ds.lyapunov.values, same.lyapunov.values)
        assert ds.sizes["exponent"] == 2 and np.isfinite(ds.lyapunov.values).all()


@pytest.fixture(scope="module")
def held_port_sweep(tmp_path_factory):
    """A sweep of two points from the shell while another process holds dask's dashboard
    port 8787: (its file, the finished process)."""
    folder = tmp_path_factory.mktemp("held")
    (folder / "grid.toml").write_text(
        "[grid]\nomega = [40.0, 50.0]\n[fixed]\nE = 0.02\n[numerics]\ntransient_periods = 1\n"
        "record_periods = 2\nsamples_per_period = 8\nmax_order = 2\n"
    )
    command = [sys.executable, "-m", "sweep", "run", "grid.toml", "--out", "maps.nc"]
    with socket.socket() as other:
        other.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            other.bind(("", 8787))
            other.listen()
        except OSError:
            pass  # another process holds it already: the same case
        proc = subprocess.run(
            [*command, "--no-figures", "--no-progress"],
            cwd=folder,
            capture_output=True,
            text=True,
            timeout=300,
        )
    return folder / "maps.nc", proc


def test_no_dashboard_warning_while_port_8787_is_held(held_port_sweep):
    """Item 8: "Port 8787 is already in use … Hosting the HTTP server on port …" beside
    another sweep; the local cluster asks for no dashboard on dask's default port."""
    store, proc = held_port_sweep
    assert proc.returncode == 0, proc.stderr
    assert "wrote maps.nc (2 grid points)" in proc.stdout
    for text in ("Port 8787 is already in use", "Hosting the HTTP server", "UserWarning"):
        assert text not in proc.stderr, proc.stderr
    assert "2 points in" in proc.stderr  # the log was captured: the sweep ran and said so


def test_initial_state_from_a_sweep_file_takes_one_point(held_port_sweep, tmp_path, capsys):
    store, _ = held_port_sweep
    out = tmp_path / "run.nc"
    code, err = exits(["simulate", *QUICK, "--initial-state", store, "--out", out], capsys)
    assert code == 2 and not out.exists()
    assert err == (
        f"error: --initial-state {str(store)!r} is a sweep of 2 points: name the one whose "
        "final state starts the run with --initial-point NAME=VALUE … (omega must be given: "
        "this sweep has 2 values of it, [40.0, 50.0])\n"
    )
    code, err = exits(
        ["simulate", *QUICK, "--initial-state", store, "--initial-point", "omega=45"], capsys
    )
    assert code == 2
    assert (
        err == "error: --initial-point: omega = 45.0 is not on the grid; its values: [40.0, 50.0]\n"
    )
    at = ["--initial-point", "omega=50", "m=1"]
    code, err = exits(["simulate", *QUICK, "--initial-state", store, *at, "--out", out], capsys)
    assert code == 0, err
    with xr.open_dataset(store) as maps:
        point = maps.sel(omega=50.0, m=1.0, kappa=1e4, d=0.0).load()
    same = sweep.simulate(T=0.01, dt=1e-4, output_dt=1e-3, initial_state=point)
    with xr.open_dataset(out) as ds:
        assert ds.attrs["start"] == "restarted at drive phase 0"
        assert ds.attrs["initial_state"].startswith(
            f"the file {str(store)!r}: the final state of a sweep point at omega = 50.0, m = 1.0"
        )
        assert ds.attrs["x0"] == float(point.final_x) != 0.0
        np.testing.assert_array_equal(ds.tip.values, same.tip.values)
        np.testing.assert_array_equal(ds.slider.values, same.slider.values)


def test_a_bad_initial_state_file_is_refused_by_name(tmp_path, capsys, warm_simulate):
    run = tmp_path / "run.nc"
    write_netcdf(warm_simulate(T=0.01, dt=1e-4, output_dt=1e-3), run)
    empty, garbage, truncated, foreign = (tmp_path / n for n in ("e.nc", "g.nc", "t.nc", "f.nc"))
    empty.write_bytes(b"")
    garbage.write_text("not a netCDF file\n")
    truncated.write_bytes(run.read_bytes()[:3000])
    xr.Dataset({"a": ("x", [1.0, 2.0])}).to_netcdf(foreign)
    cases = {
        tmp_path / "missing.nc": "is not an existing file",
        tmp_path: "is not an existing file",
        empty: "is not a readable netCDF file (it is empty: 0 bytes)",
        garbage: "is not a readable netCDF file (",
        truncated: "",
        foreign: "is neither a run's nor a sweep's file of this package: it lacks final_u,",
    }
    out = tmp_path / "out.nc"
    for path, says in cases.items():
        code, err = exits(["simulate", *QUICK, "--initial-state", path, "--out", out], capsys)
        assert code == 2, (path, err)
        assert err.startswith(f"error: --initial-state {str(path)!r} {says}"), err
        assert err.endswith(f"{STATE_FILES}\n") and "Traceback" not in err, err
        assert not out.exists()
    refusals = {
        ("--initial-point", "omega=3"): "--initial-point chooses a point of a sweep file; "
        f"--initial-state {str(run)!r} is not one",
        ("--x0", "0.01"): "--x0 cannot be combined with --initial-state",
        ("--M", "20"): f"--initial-state {str(run)!r}: initial_state has M = 25 beam unknowns",
    }
    for extra, says in refusals.items():
        code, err = exits(["simulate", *QUICK, "--initial-state", run, *extra], capsys)
        assert code == 2 and err.startswith(f"error: {says}"), err
    code, err = exits(["simulate", *QUICK, "--initial-point", "omega=3"], capsys)
    assert code == 2 and "give --initial-state FILE" in err
    code, err = exits(["simulate", "--from", run, "--lyapunov-count", "1"], capsys)
    assert code == 2 and err.startswith("error: --lyapunov-count cannot be combined with --from")
