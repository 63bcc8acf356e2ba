"""The sweep engine end to end: API, CLI, schedulers, resume, chunking, reductions."""

import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

import sweep
from kernels import status
from kernels.point.summaries import detect_period
from sweep.analysis.resonance import resonance_maps
from sweep.analysis.spectra import spectral_reductions
from sweep.engine import dispatch
from sweep.engine.compute import compute_points
from sweep.spec.grid import make_spec
from sweep.store.lineage import RUN_ATTRIBUTES
from sweep.variables.maps import resonance_peak_count
from tests.conftest import failing_first_chunk

SMALL_GRID = {"omega": [40.0, 60.0, 80.0], "m": [0.1, 1.0], "kappa": [1e4, 1e5], "d": [0.0, 0.01]}
SMALL_FIXED = {"E": 0.2}
SMALL_NUMERICS = {
    "dt": 1e-4,
    "transient_periods": 4,
    "record_periods": 4,
    "samples_per_period": 32,
    "max_order": 8,
    "strobe_count": 5,
}


def small_run(tmp_path, name="maps.nc", **kw):
    kw.setdefault("chunk_size", 5)
    return sweep.run(SMALL_GRID, SMALL_FIXED, SMALL_NUMERICS, store=tmp_path / name, **kw)


def without_history(ds: xr.Dataset) -> xr.Dataset:
    ds = ds.load()
    for name in RUN_ATTRIBUTES:  # the time it ran: all else is the file's identity
        ds.attrs.pop(name)
    return ds


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The small grid, run once on the default local scheduler."""
    path = tmp_path_factory.mktemp("ref")
    ds = small_run(path, chunk_size=64)
    return without_history(ds)


def test_dataset_is_complete_and_cf(reference):
    ds = reference
    assert dict(ds.sizes) == {
        "omega": 3,
        "m": 2,
        "kappa": 2,
        "d": 2,
        "order": 33,
        "strobe": 5,
        "node": 25,
        "exponent": 1,
        "peak": 1,
    }
    for name, var in ds.variables.items():
        assert var.attrs.get("units") and var.attrs.get("long_name"), name
    assert ds.attrs["Conventions"] == "CF-1.11"
    assert json.loads(ds.attrs["spec"])["grid"]["omega"] == [40.0, 60.0, 80.0]
    assert ds.attrs["E"] == 0.2 and ds.attrs["record_periods"] == 4
    assert list(ds.status.attrs["flag_values"]) == sorted(status.MEANINGS)
    assert "task_failed" in ds.status.attrs["flag_meanings"]
    assert (ds.status.values != status.TASK_FAILED).all()
    assert np.isfinite(ds.tip_amplitude.values).all()
    np.testing.assert_allclose(ds.order.values, np.arange(33) / 4)
    # the dominant line of a driven, damped beam is a drive harmonic
    damped = ds.sel(d=0.01)
    ratio = damped.dominant_frequency / damped.omega
    assert np.allclose(ratio, np.round(ratio * 2) / 2)


def test_grid_point_equals_simulate_plus_the_same_reductions(reference):
    nm = make_spec(SMALL_GRID, SMALL_FIXED, SMALL_NUMERICS).numerics
    point = reference.sel(omega=60.0, m=0.1, kappa=1e5, d=0.01)
    assert float(point.impacts_per_period) > 0
    dt = float(point.time_step)
    per_period = round(2 * math.pi / 60.0 / dt)
    used = int(point.transient_periods_used)  # grown in blocks of 4 until steady
    assert used % nm.transient_periods == 0 and used <= nm.max_transient_periods
    n_trans, n_rec = used * per_period, nm.record_periods * per_period
    ds = sweep.simulate(
        omega=60.0,
        m=0.1,
        kappa=1e5,
        d=0.01,
        E=0.2,
        T=(n_trans + n_rec) * dt,
        dt=dt,
        output_dt=dt,
        energy=False,
    )
    window = slice(n_trans + 1, None)  # the steps of the window (its start state excluded)
    tip = ds.tip.values
    assert float(point.tip_amplitude) == 0.5 * (tip[window].max() - tip[window].min())
    assert float(point.tip_rms) == pytest.approx(math.sqrt(np.mean(tip[window] ** 2)), rel=1e-12)
    x = ds.slider.values
    assert float(point.slider_range) == x[window].max() - x[window].min()
    every = per_period // nm.samples_per_period
    samples = tip[n_trans : n_trans + n_rec : every]
    spectral = spectral_reductions(samples[None, :], nm, np.array([int(point.period)]))
    np.testing.assert_array_equal(point.spectrum.values, spectral["spectrum"][0])
    assert float(point.noise_fraction) == spectral["noise_fraction"][0]
    bounds = slice(n_trans, None, per_period)
    strobe = np.stack([tip[bounds], ds.tip_velocity.values[bounds], (tip - x)[bounds]], axis=1)
    np.testing.assert_array_equal(point.strobe_tip.values, strobe[-nm.strobe_count :, 0])
    fine = slice(n_trans, n_trans + n_rec, every)
    scale = np.array(
        [np.ptp(tip[fine]), np.ptp(ds.tip_velocity.values[fine]), np.ptp((tip - x)[fine])]
    )
    period = detect_period(strobe, scale, nm.period_max, nm.period_tol)
    assert int(point.period) == (period if int(point.steady) else 0)
    np.testing.assert_array_equal(point.strobe_tip_velocity.values, strobe[-5:, 1])
    np.testing.assert_array_equal(point.strobe_slider.values, x[bounds][-5:])
    # the final state is the run's last one
    np.testing.assert_array_equal(point.final_u.values, ds.final_u.values)
    assert float(point.final_x) == float(ds.final_x)


@pytest.mark.parametrize("chunk_size", [1, 7])
def test_chunk_size_does_not_change_a_bit(tmp_path, reference, chunk_size):
    ds = without_history(small_run(tmp_path, chunk_size=chunk_size))
    xr.testing.assert_identical(ds, reference)


def test_two_process_local_cluster_gives_the_same_maps(tmp_path, reference):
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        ds = without_history(small_run(tmp_path, scheduler=client, chunk_size=3))
        assert len(client.scheduler_info()["workers"]) == 2
    xr.testing.assert_identical(ds, reference)


def test_cli_run_with_toml(tmp_path, reference):
    toml = tmp_path / "grid.toml"
    toml.write_text(
        "[grid]\nomega = {start = 40, stop = 80, num = 3}\nm = [0.1, 1.0]\n"
        "kappa = {start = 1e4, stop = 1e5, num = 2, log = true}\nd = [0.0, 0.01]\n"
        "[fixed]\nE = 0.2\n[numerics]\n"
        + "".join(f"{k} = {v!r}\n" for k, v in SMALL_NUMERICS.items())
    )
    out = tmp_path / "cli.nc"
    cmd = [sys.executable, "-m", "sweep", "run", str(toml), "--out", str(out), "--chunk-size", "4"]
    proc = subprocess.run([*cmd, "--no-progress"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "points/s" in proc.stderr and "wrote" in proc.stdout
    for kind in ("resonance", "spectral"):
        assert (tmp_path / f"cli_{kind}.png").stat().st_size > 5000
    with xr.open_dataset(out) as ds:
        assert "python -m sweep run" in ds.attrs["history"]
        xr.testing.assert_identical(without_history(ds), reference)
    assert not (tmp_path / "cli.nc.parts").exists()


SLOW_TOML = """[grid]
omega = [5.0, 6.0, 7.0, 8.0]
m = [1.0, 10.0]
kappa = [1e4]
d = [0.001, 0.01]
[numerics]
dt = 5e-6
transient_periods = 4
max_transient_periods = 4
record_periods = 4
"""


def test_killed_sweep_resumes_to_the_uninterrupted_result(tmp_path):
    toml = tmp_path / "slow.toml"
    toml.write_text(SLOW_TOML)
    out = tmp_path / "killed.nc"
    cmd = [
        sys.executable,
        "-m",
        "sweep",
        "run",
        str(toml),
        "--out",
        str(out),
        "--chunk-size",
        "1",
        "--no-progress",
        "--no-figures",
    ]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True
    )
    parts = tmp_path / "killed.nc.parts"
    deadline = time.time() + 120
    while time.time() < deadline and len(list(parts.glob("chunk-*.npz"))) < 3:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done_at_kill = len(list(parts.glob("chunk-*.npz")))
    assert 3 <= done_at_kill < 16, "the sweep must be killed part-way"
    assert not out.exists()
    resumed = subprocess.run(cmd, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{done_at_kill} of 16 chunks already done" in resumed.stderr
    assert not parts.exists()
    from sweep.spec.grid_file import load_toml

    fresh = sweep.run(*load_toml(toml), store=tmp_path / "fresh.nc", chunk_size=5)
    with xr.open_dataset(out) as ds:
        xr.testing.assert_identical(without_history(ds), without_history(fresh))


def test_failed_task_is_marked_and_the_sweep_goes_on(tmp_path, reference, monkeypatch):
    real = dispatch.compute_chunk
    monkeypatch.setattr(dispatch, "compute_chunk", failing_first_chunk(real))
    with pytest.warns(RuntimeWarning, match=r"1 of 5 chunk\(s\) failed .*rerun the same sweep"):
        ds = small_run(tmp_path, chunk_size=5).load()
    flat = ds.status.transpose("m", "kappa", "d", "omega").values.ravel()  # ω fastest
    assert (flat[:5] == status.TASK_FAILED).all() and (flat[5:] != status.TASK_FAILED).all()
    assert ds.attrs["failed_chunks"] == 1
    bad = ds.tip_amplitude.transpose("m", "kappa", "d", "omega").values.ravel()
    assert np.isnan(bad[:5]).all() and np.isfinite(bad[5:]).all()
    assert (tmp_path / "maps.nc.parts").exists()  # kept, so a rerun retries the failed chunk
    monkeypatch.setattr(dispatch, "compute_chunk", real)
    xr.testing.assert_identical(without_history(small_run(tmp_path, chunk_size=5)), reference)
    assert not (tmp_path / "maps.nc.parts").exists()


def test_unstable_point_is_flagged_and_the_others_computed(tmp_path):
    grid = {"omega": [30.0], "m": [0.001, 10.0], "kappa": [1e6], "d": [0.01]}
    # the contact cap off: at Δt_p·√(κ(2/h + 1/m)) = 0.1 the staggered step would be stable
    numerics = dict(SMALL_NUMERICS, scheme="staggered", max_contact_resolution=0.0)
    ds = sweep.run(grid, numerics=numerics, store=tmp_path / "s.nc")
    codes = ds.status.values.ravel()
    assert codes[0] == status.STAGGERED_UNSTABLE and codes[1] in (
        status.OK,
        status.DEEP_PENETRATION,
        status.UNDER_RESOLVED,  # computed, its impacts beyond numerics §8's 0.1
    )
    amp = ds.tip_amplitude.values.ravel()
    assert np.isnan(amp[0]) and np.isfinite(amp[1])
    assert ds.period.values.ravel()[0] == -1


def test_period_one_at_low_forcing():
    spec = make_spec(
        {"omega": [10.0, 30.0], "d": [0.01]},
        {"E": 0.01},
        {"transient_periods": 20, "record_periods": 20},
    )
    out = compute_points(spec, spec.points(0, 2))
    assert list(out["period"]) == [1, 1]
    assert (out["impacts_per_period"] == 0).all()
    assert (out["noise_fraction"] < 1e-6).all()


def strobe_of(phase: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(phase), np.sin(phase), 0.5 * np.cos(phase)], axis=1)


def test_period_detector_on_built_signals():
    j = np.arange(41)
    scale = np.ones(3)
    golden = (math.sqrt(5) - 1) / 2
    assert detect_period(strobe_of(2 * math.pi * golden * j), scale, 8, 1e-3) == 0
    assert detect_period(strobe_of(2 * math.pi * j / 3), scale, 8, 1e-3) == 3
    assert detect_period(strobe_of(2 * math.pi * j / 3), scale, 2, 1e-3) == 0
    period_two = strobe_of(math.pi * j) + 1e-6 * np.random.default_rng(0).standard_normal((41, 3))
    assert detect_period(period_two, scale, 8, 1e-3) == 2
    assert detect_period(strobe_of(0.0 * j), scale, 8, 1e-3) == 1


def test_resonance_of_a_clean_curve():
    spec = make_spec({"omega": np.linspace(10, 100, 10)})
    amp = np.zeros(spec.shape)
    amp[:, 0, 0, 0] = [1, 2, 5, 2, 1, 1, 1, 3, 1, 1]
    res_omega, res_amp = resonance_maps(amp, spec.axes["omega"], resonance_peak_count(10))
    assert res_omega[0, 0, 0, :2].tolist() == [30.0, 80.0]
    assert res_amp[0, 0, 0, :2].tolist() == [5.0, 3.0]
    assert np.isnan(res_omega[0, 0, 0, 2:]).all()


def test_noise_fraction_counts_the_lines_of_the_detected_period():
    """A period-4 signal has lines at multiples of ω/4: broadband for the ω/2 grid, not for
    its own period; a period-3 one (R = 40: lines between bins) is judged over 39 periods."""
    nm = make_spec({"omega": [10.0]}, {}, {"record_periods": 40}).numerics
    t = np.arange(40 * 64) / 64  # in drive periods
    four = np.sin(2 * np.pi * t / 4) + 0.3 * np.sin(2 * np.pi * 3 * t / 4) + np.sin(2 * np.pi * t)
    three = np.sin(2 * np.pi * t / 3) + np.sin(2 * np.pi * t)
    tips = np.stack([four, four, three, three])
    out = spectral_reductions(tips, nm, np.array([0, 4, 0, 3]))
    noise = out["noise_fraction"]
    assert noise[0] == pytest.approx(1.09 / 2.09, rel=1e-9)  # ω/4 and 3ω/4 off the ω/2 grid
    assert noise[1] < 1e-25
    assert noise[2] > 0.45 and noise[3] < 1e-25


def test_hann_window_keeps_amplitudes_and_cuts_the_leak():
    """A sine of amplitude 0.3 on a bin (a period-1 window, which closes) reads 0.3 either
    way; a line between bins leaks into a floor without a taper and far less with Hann's."""
    plain = make_spec({"omega": [10.0]}, {}, {"record_periods": 40}).numerics
    hann = make_spec({"omega": [10.0]}, {}, {"record_periods": 40, "window": "hann"}).numerics
    t = np.arange(40 * 64) / 64
    on_bin = 0.3 * np.sin(2 * np.pi * t)
    off_bin = 0.3 * np.sin(2 * np.pi * t / 9)  # period 9 in a window of 40
    for nm in (plain, hann):
        spectrum = spectral_reductions(on_bin[None], nm, np.array([1]))["spectrum"][0]
        assert spectrum[40] == pytest.approx(0.3, rel=1e-12)
    far = slice(200, None)  # orders 5 and up: far from the line at 1/9
    leak_plain = spectral_reductions(off_bin[None], plain)["spectrum"][0][far].max()
    leak_hann = spectral_reductions(off_bin[None], hann)["spectrum"][0][far].max()
    assert leak_hann < 1e-3 * leak_plain
    with pytest.raises(ValueError, match=r"window must be one of \['hann', 'none'\], got 'box'"):
        make_spec({"omega": [10.0]}, {}, {"window": "box"})


def test_chunks_are_submitted_longest_first(tmp_path, monkeypatch):
    """With the contact cap, a κ = 1e5 line takes 2.3 × the steps of a κ = 1e4 one, and a
    low ω line more than a high one: the costliest chunks go first, so the last tasks of a
    sweep are short; beyond MAX_ORDERED_CHUNKS the order is left alone."""
    from kernels.containers import PARAM
    from sweep.store.parts import ChunkStore

    grid = {"omega": [10.0, 20.0], "m": [1.0], "kappa": [1e4, 1e5], "d": [0.0, 0.01]}
    spec = make_spec(grid, {}, {"transient_periods": 2, "record_periods": 2})
    chunks = ChunkStore.open(tmp_path / "o.nc", spec, 2, "test")  # a chunk is one ω line
    lines = [spec.points(*chunks.chunk_range(i))[0] for i in range(chunks.n_chunks)]
    kappas = [float(row[PARAM.kappa]) for row in lines]
    assert kappas == [1e4, 1e4, 1e5, 1e5]  # in grid order (κ before d)
    order = dispatch.longest_first(spec, chunks, list(range(4)))
    assert [kappas[i] for i in order] == [1e5, 1e5, 1e4, 1e4]
    monkeypatch.setattr(dispatch, "MAX_ORDERED_CHUNKS", 3)
    assert dispatch.longest_first(spec, chunks, list(range(4))) == [0, 1, 2, 3]


def test_the_expected_time_is_measured_on_this_machine(tmp_path, caplog):
    """After the kernels are warm the sweep times a calibration run and says how long it
    should take at that speed on the cluster's cores; the rate is this machine's (a
    positive number of point-steps per second, from compute.measure_rate)."""
    import re

    from sweep.engine.compute import measure_rate

    numerics = {"transient_periods": 2, "record_periods": 2, "lyapunov_count": 1}
    with caplog.at_level("INFO", logger="sweep"):
        sweep.run({"omega": [30.0, 40.0]}, {}, numerics, store=tmp_path / "e.nc", progress=False)
    found = re.search(r"expected ≈ (\S+) s on (\d+) cores? at this machine's (\S+) point-steps/s",
                      caplog.text)  # fmt: skip
    assert found, caplog.text
    assert float(found[1]) > 0 and int(found[2]) >= 1 and float(found[3]) > 1e5
    # a grid large enough to be sampled: its own points' rate; a small one: the fixed points'
    spec = make_spec({"omega": np.linspace(20, 100, 40)}, {}, numerics)
    assert measure_rate(spec) > 1e5
    assert measure_rate(make_spec({"omega": [30.0]}, {}, numerics)) > 1e5


def test_a_cold_cache_is_announced_before_the_compile(tmp_path, monkeypatch):
    """The first run says it compiles (and for how long) before it does: the notice reads
    the batched kernel's index in Numba's cache folder, warm here, absent elsewhere."""
    from kernels.lanes.pool import run_pool
    from sweep.engine import warmup

    run_pool.py_func  # noqa: B018 (the dispatcher is built)
    assert warmup.on_disk()
    monkeypatch.setattr(run_pool._cache._cache_file, "_index_path", str(tmp_path / "no.nbi"))
    assert not warmup.on_disk()
    assert not warmup.on_disk(True) and not warmup.on_disk(False)
