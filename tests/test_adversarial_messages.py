"""the user's mistakes and the environment's failures as messages, not tracebacks.

Each case asserts the exact outcome: the exit code (2 for bad input, 1 for the
environment, 130 for Ctrl-C) and the key words of the message, or, where the input is
legal, a file equal to a clean run's. The grids are tiny: the file runs in well under a
minute.
"""

import errno
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import sweep
from sweep.cli.commands import main
from sweep.figures import maps as maps_plot
from sweep.store.manifest import MANIFEST, manifest_checksum
from sweep.store.writer import MapsWriter
from tests.adversary import GRID, NUMERICS, TOML, clean, exits, run
from tests.conftest import sigint_default
from tests.test_adversarial import write_parts

OTHER = {"E": 0.5}  # another spec on the same grid
QUICK = ["--T", "0.01", "--dt", "1e-4", "--output_dt", "1e-3"]  # a simulate of 100 steps


@pytest.fixture(scope="module")
def maps(tmp_path_factory, client) -> Path:
    """A finished sweep file (GRID), to copy and damage."""
    store = tmp_path_factory.mktemp("maps") / "maps.nc"
    run(store, client).close()
    return store


def warnings_of(caplog) -> str:
    return "\n".join(r.getMessage() for r in caplog.records if r.levelname == "WARNING")


# --- names and paths the file system cannot take ---------------------------------------


@pytest.mark.parametrize("length", [250, 251])
def test_a_store_name_beyond_name_max_is_refused_with_the_usable_length(tmp_path, capsys, length):
    """251+ characters raised OSError (a traceback); 250, whose parts folder is 256, was a
    write failure with advice about disk space (exit 1)."""
    (tmp_path / "g.toml").write_text(TOML)
    store = tmp_path / ("a" * length)
    code, err = exits(["run", tmp_path / "g.toml", "--out", store, "--no-figures"], capsys)
    assert code == 2, err
    assert f"its name is {length} bytes and {length + 6} with the suffix '.parts'" in err
    assert "limit of 255 bytes a name (NAME_MAX); use a name of at most 249 bytes" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.toml"]  # nothing was begun


def test_a_simulate_name_beyond_name_max_is_refused(tmp_path, capsys):
    code, err = exits(["simulate", *QUICK, "--out", tmp_path / ("s" * 256)], capsys)
    assert code == 2, err
    assert "its name is 256 bytes, beyond this file system's limit of 255 bytes" in err
    assert "use a name of at most 255 bytes" in err


def test_legal_names_up_to_the_limit_are_written(tmp_path, client, reference, capsys):
    """A name of 243 to 255 bytes is legal, but its temporary copy (name + ".XXXXXXXX.tmp")
    was not: it was refused as a disk's write failure. The temporary name is cut instead."""
    store = tmp_path / ("a" * 249)  # its parts folder, 255 bytes, is the longest name
    xr.testing.assert_identical(clean(run(store, client)), reference)
    assert sorted(p.name for p in tmp_path.iterdir()) == [store.name, store.name + ".lock"]
    out = tmp_path / ("s" * 255)
    code, err = exits(["simulate", *QUICK, "--out", out], capsys)
    assert code == 0, err
    with xr.open_dataset(out) as ds:
        assert ds.attrs["steps"] == 100


def test_a_path_beyond_path_max_is_refused(tmp_path, capsys):
    """A path longer than PATH_MAX raised OSError from a stat (a traceback)."""
    deep = tmp_path.joinpath(*["b" * 200] * 21) / "x.nc"  # over 4200 bytes
    (tmp_path / "g.toml").write_text(TOML)
    code, err = exits(["run", tmp_path / "g.toml", "--out", deep, "--no-figures"], capsys)
    assert code == 2, err
    assert "is too long: the paths written for it reach" in err
    assert "beyond this system's limit of 4095 (PATH_MAX); use a shorter path" in err
    code, err = exits(["simulate", *QUICK, "--out", deep], capsys)
    assert code == 2 and "(PATH_MAX); use a shorter path" in err


def test_figure_names_too_long_are_refused_before_the_sweep(tmp_path, capsys):
    (tmp_path / "g.toml").write_text(TOML)
    store = tmp_path / ("c" * 242 + ".nc")  # legal, but c…c_resonance.png is not
    code, err = exits(["run", tmp_path / "g.toml", "--out", store], capsys)
    assert code == 2, err
    assert "its figures' names (cccccccccccccccccccc…_resonance.png) would be 256 bytes" in err
    assert "(NAME_MAX); use a shorter name, or pass --no-figures" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.toml"]


# --- netCDF files this package did not write -------------------------------------------


def _foreign(path: Path) -> None:  # another tool's maps: a tip_amplitude on its own
    xr.Dataset({"tip_amplitude": ("w", np.arange(3.0))}).to_netcdf(path)


def _empty_spec(path: Path) -> None:
    ds = xr.Dataset({"tip_amplitude": ("w", np.arange(3.0)), "final_u": ("w", np.zeros(3))})
    ds.attrs["spec"] = "{}"
    ds.to_netcdf(path)


def _edited(maps: Path, change):
    def write(path: Path) -> None:
        with xr.open_dataset(maps) as ds:
            change(ds.load()).to_netcdf(path)

    return write


@pytest.mark.parametrize(
    "make,message",
    [
        (_foreign, "is not a sweep file of this version: it lacks the spec attribute and the "
         "final state (variable final_u)"),
        (_empty_spec, "its spec attribute is not a sweep's spec (no 'axes')"),
        ("no omega", "is not a complete sweep file of this package: it lacks the grid dims "
         "omega (no coordinate)"),
        ("no status", "it lacks the variable(s) ['status'], which its spec calls for"),
        ("spec not JSON", "its spec attribute is not JSON (Expecting value: line 1 column 1 "
         "(char 0); it starts 'garbage{'"),
        ("strings", "variable(s) final_x (<U"),
        ("empty", "(it is empty: 0 bytes)"),
    ],
)  # fmt: skip
def test_a_file_this_package_did_not_write_is_refused_naming_what_it_lacks(
    tmp_path, capsys, maps, make, message
):
    """plot and simulate --from on another tool's netCDF raised KeyError 'axes' or
    'omega'; a spec that is not JSON said only "Expecting value: line 1 column 1"; state
    variables of strings raised TypeError from np.isfinite; an empty file got xarray's
    advice to install IO backends."""
    path = tmp_path / "other.nc"
    edits = {
        "no omega": lambda ds: ds.drop_vars("omega"),
        "no status": lambda ds: ds.drop_vars("status"),
        "spec not JSON": lambda ds: ds.assign_attrs(spec="garbage{"),
        "strings": lambda ds: ds.assign(final_x=ds["final_x"].astype(str)),
    }
    if make == "empty":
        path.write_bytes(b"")
    elif isinstance(make, str):
        _edited(maps, edits[make])(path)
    else:
        make(path)
    code, err = exits(["plot", path, "--out", tmp_path / "figures"], capsys)
    assert code == 2 and f"store '{path}'" in err and message in err, err
    assert not list((tmp_path / "figures").iterdir())
    argv = ["simulate", "--from", path, "--at", "omega=60", "--out", tmp_path / "run.nc"]
    code, err = exits(argv, capsys)
    assert code == 2 and f"store '{path}'" in err and message in err, err
    assert not (tmp_path / "run.nc").exists()


def test_a_continuation_state_of_strings_is_named(tmp_path, capsys):
    """The previous point's state as strings raised TypeError from np.isfinite."""
    store = tmp_path / "cont.nc"
    continuation = {"axis": "omega", "direction": "up"}
    sweep.run(GRID, None, NUMERICS, store=store, continuation=continuation, progress=False)
    edited = tmp_path / "edited.nc"
    _edited(store, lambda ds: ds.assign(final_xdot=ds["final_xdot"].astype(str)))(edited)
    argv = ["simulate", "--from", edited, "--at", "omega=60", "--out", tmp_path / "r.nc"]
    code, err = exits(argv, capsys)
    assert code == 2 and "variable(s) final_xdot (<U" in err and "hold no numbers" in err


def test_an_initial_state_of_strings_or_nan_is_named(warm_simulate):
    """A NaN clock raised "cannot convert float NaN to integer" (or ran into a non-finite
    state blamed on the drive), a string one "invalid literal for int()": no name."""
    state = warm_simulate(T=0.01, dt=1e-4, output_dt=1e-3)
    nan_time = state.assign(final_time=state["final_time"] * np.nan)
    with pytest.raises(ValueError, match=r"non-finite values in \['final_time'\]"):
        warm_simulate(T=0.01, dt=1e-4, output_dt=1e-3, omega=33.0, initial_state=nan_time)
    nan_cos = state.assign(final_drive_cos=state["final_drive_cos"] * np.nan)
    with pytest.raises(ValueError, match=r"non-finite values in \['final_drive_cos'\]"):
        warm_simulate(T=0.01, dt=1e-4, output_dt=1e-3, initial_state=nan_cos)
    text = state.assign(final_step=xr.DataArray("abc"))
    with pytest.raises(ValueError, match=r"initial_state final_step must hold numbers, got <U3"):
        warm_simulate(T=0.01, dt=1e-4, output_dt=1e-3, initial_state=text)
    text = state.assign(final_x=xr.DataArray("abc"))
    with pytest.raises(ValueError, match=r"initial_state final_x must hold numbers"):
        warm_simulate(T=0.01, dt=1e-4, output_dt=1e-3, initial_state=text)


@pytest.mark.filterwarnings("ignore:simulate.*penetration_beyond_stop_gap:RuntimeWarning")
def test_simulate_out_onto_a_points_run_is_not_a_sweeps_store(tmp_path, capsys, maps):
    """A point's run (simulate --from) has its sweep's spec hash: writing it again was
    refused as "a sweep's store"."""
    out = tmp_path / "point.nc"
    argv = ["simulate", "--from", maps, "--at", "omega=60", "--out", out]
    assert exits(argv, capsys)[0] == 0
    code, err = exits(argv, capsys)
    assert code == 0, err


def test_a_plot_format_is_checked_before_the_run(tmp_path, capsys):
    """--plot run.xyz was refused by matplotlib after the run and its file were written."""
    out = tmp_path / "run.nc"
    code, err = exits(["simulate", *QUICK, "--out", out, "--plot", tmp_path / "run.xyz"], capsys)
    assert code == 2 and "--plot" in err and "has the suffix '.xyz'" in err and ".png" in err
    assert not out.exists()


# --- the parts folder: messages that say what is true ----------------------------------


def test_a_full_disk_at_consolidation_counts_every_chunk_kept(
    tmp_path, client, reference, monkeypatch
):
    """The count was taken when the file was opened: "the 0 of 3 chunks finished so far
    are kept" when all 3 were."""
    store = tmp_path / "maps.nc"

    def full(self, attrs, resonances):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(store))

    real = MapsWriter.finish
    monkeypatch.setattr(MapsWriter, "finish", full)
    with pytest.raises(sweep.SweepError, match=r"No space left on device. The 3 of 3 chunks"):
        run(store, client)
    monkeypatch.setattr(MapsWriter, "finish", real)
    xr.testing.assert_identical(clean(run(store, client)), reference)


def test_an_hdf_error_on_a_nearly_full_disk_says_the_disk_is_full(
    tmp_path, client, reference, monkeypatch
):
    """A full disk reaches netCDF4 as a bare "NetCDF: HDF error" (no ENOSPC): the message
    now says how little the disk holding the store has free."""
    store = tmp_path / "maps.nc"

    def hdf_error(self, attrs, resonances):
        raise RuntimeError("NetCDF: HDF error")

    real_finish, real_usage = MapsWriter.finish, shutil.disk_usage
    monkeypatch.setattr(MapsWriter, "finish", hdf_error)
    monkeypatch.setattr(shutil, "disk_usage", lambda path: real_usage(path)._replace(free=12288))
    with pytest.raises(sweep.SweepError) as failed:
        run(store, client)
    text = str(failed.value)
    assert "NetCDF: HDF error (the disk holding it has only 12 KiB free: most likely full)" in text
    assert "The 3 of 3 chunks" in text
    monkeypatch.setattr(MapsWriter, "finish", real_finish)
    monkeypatch.setattr(shutil, "disk_usage", real_usage)
    xr.testing.assert_identical(clean(run(store, client)), reference)


def forge(parts: Path, change) -> None:
    """Edit the manifest and recompute its checksum (its spec_hash left as it was)."""
    path = parts / MANIFEST
    manifest = json.loads(path.read_text())
    change(manifest)
    body = {k: v for k, v in manifest.items() if k != "checksum"}
    manifest["checksum"] = manifest_checksum(body)
    path.write_text(json.dumps(manifest))


def test_a_different_spec_says_what_differs(tmp_path, client):
    """Equal hashes of different specs were shown as "(hash X, this spec X)"."""
    store = tmp_path / "maps.nc"
    parts = write_parts(store).parts
    forge(parts, lambda m: m["spec"]["fixed"].update(E=0.5))
    with pytest.raises(ValueError) as refused:
        run(store, client)
    text = str(refused.value)
    assert "records this spec's hash" in text and "but another spec (fixed.E 0.5 there, " in text
    assert "it was edited" in text and "different spec (hash" not in text
    other = tmp_path / "other.nc"
    write_parts(other, OTHER, chunks=(0,))
    with pytest.raises(ValueError, match=r"different spec \(hash \w+, this spec \w+; fixed.E 0.5 "
                       r"there, 0.2 here\)"):  # fmt: skip
        run(other, client)


def test_a_damaged_manifest_is_not_called_missing(tmp_path, client, reference, caplog):
    store = tmp_path / "maps.nc"
    parts = write_parts(store).parts
    (parts / MANIFEST).write_text("{not json")
    xr.testing.assert_identical(clean(run(store, client, overwrite=True)), reference)
    text = warnings_of(caplog)
    assert "3 chunk file(s) that cannot be verified (its manifest is damaged or unreadable" in text
    assert "has no manifest" not in text
    dangling = tmp_path / "dangling.nc"
    parts = write_parts(dangling).parts
    (parts / MANIFEST).unlink()
    (parts / MANIFEST).symlink_to(tmp_path / "nowhere")
    with pytest.raises(ValueError, match=r"is damaged or was edited \(a link to '.*nowhere', "
                       r"which does not exist\)"):  # fmt: skip
        run(dangling, client)


# --- schedulers ------------------------------------------------------------------------


def _closed_port() -> int:
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    sock.close()
    return port


@pytest.mark.parametrize("scheme", ["ws", "wss", "tls"])
def test_a_refused_port_of_any_tcp_protocol_is_refused(tmp_path, scheme):
    """ws://127.0.0.1:1 was "accepted a connection but did not answer" after the timeout."""
    address = f"{scheme}://127.0.0.1:{_closed_port()}"
    with pytest.raises(
        sweep.SweepError, match=rf"cannot reach the dask scheduler at {address}: Connection refused"
    ):
        sweep.run(GRID, numerics=NUMERICS, store=tmp_path / "x.nc", scheduler=address, timeout=2)
    assert not list(tmp_path.iterdir())


def test_tls_without_certificates_and_inproc_are_named(tmp_path):
    """tls:// to a listener was "not dask's protocol" (TypeError: no ssl_context); inproc://
    can never be reached from another process."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen()
    address = f"tls://127.0.0.1:{sock.getsockname()[1]}"
    try:
        with pytest.raises(sweep.SweepError, match=r"need dask's TLS settings"):
            sweep.run(GRID, numerics=NUMERICS, store=tmp_path / "x.nc", scheduler=address)
    finally:
        sock.close()
    with pytest.raises(ValueError, match=r"an inproc:// address names a scheduler inside"):
        sweep.run(GRID, numerics=NUMERICS, store=tmp_path / "x.nc", scheduler="inproc://x/1/2")


# --- plots -----------------------------------------------------------------------------


def test_an_interrupted_plot_lists_what_it_wrote(tmp_path, capsys, maps, monkeypatch):
    """Ctrl-C after three figures said "interrupted: nothing was written"."""

    def interrupted(ds, **kw):
        raise KeyboardInterrupt

    monkeypatch.setitem(maps_plot.PLOTS, "status", interrupted)
    kinds = ["resonance", "period", "noise", "status"]
    code, err = exits(["plot", maps, "--out", tmp_path, "--kind", *kinds], capsys)
    written = [tmp_path / f"maps_{kind}.png" for kind in kinds[:3]]
    assert code == 130
    assert (
        f"interrupted; 3 file(s) written before it are kept: {', '.join(map(str, written))}" in err
    )
    assert all(p.is_file() for p in written)


def test_plot_by_default_skips_the_maps_a_sweep_has_not(tmp_path, capsys, maps, monkeypatch):
    """The default, every map, exited 2 after seven maps: a sweep without Floquet
    multipliers has no Floquet map."""
    drawn = []
    for kind in maps_plot.PLOTS:  # the drawing is tested elsewhere: here, what is drawn
        monkeypatch.setitem(
            maps_plot.PLOTS, kind, lambda ds, path, kind=kind, **kw: drawn.append(kind)
        )
    code = main(["plot", str(maps), "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0
    assert "skipped the floquet map: it ran with floquet = false" in out
    assert "skipped the basin map: it has 0 of the two initial-state axes" in out
    assert "floquet" not in drawn and "basin" not in drawn and "status" in drawn


def test_every_status_code_has_a_colour(reference):
    """A seventh status code left the status map with six colours: every map raised."""
    assert maps_plot.status_map(reference) is not None


@pytest.mark.parametrize("delay", [0.3, 1.0])
def test_ctrl_c_while_the_cli_starts_is_a_message(tmp_path, delay):
    """A Ctrl-C in the first seconds (NumPy, xarray, dask, matplotlib being imported) gave a
    KeyboardInterrupt traceback of the imports; it is one line now, whenever it lands."""
    (tmp_path / "g.toml").write_text("[grid]\nomega = [40.0, 60.0]\nm = [1.0]\n")
    cmd = [sys.executable, "-m", "sweep", "run", "g.toml", "--no-figures", "--no-progress"]
    proc = subprocess.Popen(
        cmd, cwd=tmp_path, stderr=subprocess.PIPE, start_new_session=True,
        preexec_fn=sigint_default,
    )  # fmt: skip
    time.sleep(delay)
    os.kill(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    err = err.decode()
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith("interrupted")
    assert proc.returncode in (130, -signal.SIGINT)  # -2: Python's own exit on SIGINT
