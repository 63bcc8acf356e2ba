"""Numbers that were wrong with status ok, and work that never ended.

A step far too large for the beam or the drive, a slider offset beyond float64's resolution,
squares beyond float64's range, a run whose cost the limits did not count (nodes × steps)
and a sweep whose workers are all gone. Each case asserts the exact outcome: refused before
any work with which message, a status that says what is lost, or a clear SweepError with the
chunks kept (and a resume to the clean result).
"""

import math
import sys
import threading
import time
import warnings

import numpy as np
import pytest
import xarray as xr

import sweep
from kernels import status
from sweep.analysis import verdict
from sweep.engine import dispatch
from sweep.engine.compute import compute_chunk, compute_points
from sweep.spec import limits, stability
from sweep.spec.grid import make_spec
from sweep.store.parts import parts_of
from tests.adversary import NUMERICS, clean, exits, run

FAR_STOPS = {"g1": 1e300, "g2": 1e300}  # no contact, whatever the tip does


def one_point(omega, fixed=None, numerics=None):
    spec = make_spec({"omega": [omega]}, fixed or {}, {**NUMERICS, **(numerics or {})})
    return compute_points(spec, spec.points(0, 1))


# --- the step against the beam and the drive ----------------------------------------------


def test_simulate_refuses_a_step_the_beam_cannot_follow(tmp_path, capsys, warm_simulate):
    """ω 55, κ 1e-3, wide gaps, dt 0.05 ran with status ok (2 steps a drive
    period, ω₁·Δt = 3): only the contact resolution was checked, never ω₁·Δt or ω·Δt."""
    out = tmp_path / "r.nc"
    case = ["--omega", "55", "--kappa", "1e-3", "--g1", "10", "--g2", "10"]
    code, err = exits(["simulate", *case, "--dt", "0.05", "--output_dt", "0.05", "--out", out],
                      capsys)  # fmt: skip
    assert code == 2 and not out.exists()
    assert (
        "error: dt = 0.05 is too large for the motion it must follow: ω₁·Δt = 3.04 (ω₁ = "
        "60.9, the beam's first mode) and ω·Δt = 2.75 (the drive, ω = 55) > 0.5 rad a step. "
        "HHT-α is stable at any step but its frequency error grows as (ω·Δt)²/12" in err
    )
    assert err.rstrip().endswith("use dt <= 0.00821 (0.5/max(ω₁, ω))")
    # the drive alone, above the beam's first mode
    with pytest.raises(ValueError, match=r"^dt = 0\.001 is too large .*: ω·Δt = 1 \(the drive, "
                       r"ω = 1000\) > 0\.5 rad a step\..*use dt <= 0\.0005 "):  # fmt: skip
        warm_simulate(omega=1000.0, T=0.01, dt=1e-3, output_dt=1e-3)
    # the step run_grid takes counts, not the dt asked for: output_dt 1e-3 shortens 0.05
    ds = warm_simulate(omega=55.0, kappa=1e-3, g1=10.0, g2=10.0, T=0.01, dt=0.05)
    assert ds.attrs["time_step"] == 1e-3
    assert stability.first_frequency(300.0) == pytest.approx(60.899, abs=1e-3)  # numerics §6


def test_a_sweep_refuses_steps_the_drive_or_the_beam_cannot_follow():
    """A sweep's Δt_p is at most a period over samples_per_period: S = 8 with a large dt put
    ω·Δt_p at 0.785 (8 steps a period); a soft κ leaves dt itself as Δt_p for the beam."""
    grid = {"omega": {"start": 100.0, "stop": 1e4, "num": 5}}
    with pytest.raises(ValueError) as refused:
        make_spec(grid, {}, {**NUMERICS, "dt": 1.0, "samples_per_period": 8})
    assert str(refused.value).startswith(
        "dt = 1.0 is too large for the motion the points must follow: ω·Δt_p = 2π/8 = 0.785 "
        "(at ω = 7525: 8 steps a drive period, samples_per_period = 8) > 0.5 rad a step."
    )
    assert str(refused.value).endswith("use dt <= 5e-5, or samples_per_period >= 14")
    soft = {"omega": [5.0], "kappa": [1e-3]}
    with pytest.raises(ValueError) as refused:
        make_spec(soft, {}, {**NUMERICS, "dt": 0.05})
    assert str(refused.value).startswith(
        "dt = 0.05 is too large for the motion the points must follow: ω₁·Δt_p = 2.39 (ω₁ = "
        "60.9, the beam's first mode λ₁²·√a² at a2 = 300, numerics §6; Δt_p up to 0.0393) > 0.5"
    )
    assert str(refused.value).endswith("use dt <= 0.00821")
    # the bounds are the method's, not costs: no limits do not lift them
    with pytest.raises(ValueError, match="too large for the motion"):
        make_spec(soft, {}, {**NUMERICS, "dt": 0.05}, limits.NO_LIMITS)
    make_spec(soft, {}, {**NUMERICS, "dt": 0.008})  # within the bound


# --- the slider's offset against float64's resolution -------------------------------------


def test_a_slider_offset_float64_cannot_follow_is_refused(capsys, tmp_path, warm_simulate):
    """x0 = 1e15 (the lower stop at the tip, g1 = 1e15) lost the slider's motion
    below float64's spacing there (0.125) and gave 329 impacts with status ok. The same
    stops from a slider at 0 run; the bound is N·spacing/2 against the clearances."""
    out = tmp_path / "r.nc"
    code, err = exits(["simulate", "--x0", "1e15", "--g1", "1e15", "--out", out], capsys)
    assert code == 2 and not out.exists()
    assert (
        "error: simulate: x0 = 1000000000000000.0 is too far from 0 for float64 to follow the "
        "slider: at |x| ≈ 1e15 a position is rounded to 0.125, and over the run's 2e5 steps "
        "the rounding can drift by N·spacing/2 = 1.25e4, more than 0.001 of E, the drive's "
        "amplitude (the tip starts on a stop) (0.2); need |x0|, |u0| <= about 9e6 here. The "
        "motion depends on x0 only through the stops' places x0 - g1 and x0 + g2: give the "
        "same stops from a slider at 0, x0 = 0, g1 = 0.0, g2 = 1000000000000000.1" in err
    )
    kw = dict(d=0.01, T=0.2, energy=False)
    twin = warm_simulate(x0=0.0, g1=0.0, g2=1e15 + 0.1, **kw)  # what the message proposes
    assert int(twin.n_impacts) >= 1
    # within the bound the offset run follows its shifted twin (NOTES-style measurement)
    near = warm_simulate(x0=1e5, g1=1e5, g2=0.1, **kw)
    shifted = warm_simulate(x0=0.0, g1=0.0, g2=1e5 + 0.1, **kw)
    assert int(near.n_impacts) == int(shifted.n_impacts)
    np.testing.assert_allclose(near.slider - 1e5, shifted.slider, atol=1e-6)
    with pytest.raises(ValueError, match=r"^this sweep's x0 = 1000000000000000\.0 is too far"):
        make_spec({"omega": [40.0], "x0": [0.0, 1e15]}, {"g1": 1e15}, NUMERICS)


# --- squares beyond float64's range --------------------------------------------------------


@pytest.mark.parametrize(
    "omega,fixed",
    [(10.0, {"E": 1e155, **FAR_STOPS}), (1e12, {}), (10.0, {"E": 1e-160})],
    ids=["overflow", "underflow-omega", "underflow-E"],
)
def test_squares_beyond_float64_are_a_status_not_ok(omega, fixed):
    """E 1e155 without contact gave tip_rms inf, ω 1e12 (a tip of 3e-197) tip_rms
    0 and dominant frequency 0, each with status ok. Now status OUT_OF_RANGE, those numbers
    NaN, the others (the amplitude) kept."""
    out = one_point(omega, fixed)
    assert out["status"][0] == status.OUT_OF_RANGE
    for name in ("tip_rms", "dominant_frequency", "noise_fraction"):
        assert math.isnan(out[name][0]), name
    assert np.isnan(out["spectrum"][0]).all()
    assert np.isfinite(out["tip_amplitude"][0]) and out["tip_amplitude"][0] > 0
    assert out["regime"][0] == verdict.INVALID  # status not ok
    assert status.MEANINGS[status.OUT_OF_RANGE] == "reduction_out_of_float64_range"
    # inside the range: ok, finite
    ok = one_point(10.0, {"E": 1e150, **FAR_STOPS})
    assert ok["status"][0] == status.OK and np.isfinite(ok["tip_rms"][0])
    assert ok["tip_rms"][0] / ok["tip_amplitude"][0] == pytest.approx(0.5897, abs=1e-3)


def test_a_sweep_file_flags_out_of_range_points(tmp_path, caplog):
    """... and its log says how many points are not ok (it exited 0 without a word)."""
    spec_grid = {"omega": [10.0], "E": [0.2, 1e155]}
    with caplog.at_level("WARNING", logger="sweep"):
        ds = sweep.run(spec_grid, FAR_STOPS, NUMERICS, store=tmp_path / "m.nc", progress=False)
    said = [r.getMessage() for r in caplog.records if "points are not ok" in r.getMessage()]
    assert len(said) == 1
    assert said[0].startswith("1 of 2 points are not ok: 1 reduction_out_of_float64_range")
    assert "scale E" in said[0]
    assert ds.status.squeeze().values.tolist() == [status.OK, status.OUT_OF_RANGE]
    assert "reduction_out_of_float64_range" in ds.status.attrs["flag_meanings"]
    assert np.isnan(ds.tip_rms.squeeze().values[1]) and np.isfinite(ds.tip_rms.values).sum() == 1


def test_simulate_energy_overflow_is_a_status_not_inf(warm_simulate):
    with pytest.warns(RuntimeWarning) as caught:
        ds = warm_simulate(E=1e155, **FAR_STOPS, T=0.01, dt=1e-4, output_dt=1e-3, energy=True)
    message = str(caught[0].message)
    assert message.startswith(
        "simulate(omega=10.0, E=1e+155): kinetic_energy, elastic_energy, support_work, "
        "total_energy, energy_balance_error overflowed float64 and are NaN, status 6 "
        "(reduction_out_of_float64_range)"
    )
    assert ds.attrs["status"] == status.OUT_OF_RANGE
    assert ds.attrs["status_meaning"] == "reduction_out_of_float64_range"
    kinetic = ds.kinetic_energy.values  # 0 at rest, then beyond float64
    assert kinetic[0] == 0.0 and np.isnan(kinetic[1:]).all() and not np.isinf(kinetic).any()
    assert np.isfinite(ds.tip).all()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fine = warm_simulate(E=1e150, **FAR_STOPS, T=0.01, dt=1e-4, output_dt=1e-3, energy=True)
    assert fine.attrs["status"] == status.OK


# --- the limits count nodes × steps --------------------------------------------------------


def test_simulate_limits_count_nodes_times_steps(capsys, tmp_path, monkeypatch):
    """simulate --M 1000000 ran about 50 minutes with no refusal (2e5 steps, within
    max_steps_per_point): the limits counted steps, not nodes × steps."""
    module = sys.modules["sweep.single_run.simulation"]

    def never(*args, **kw):  # before the fix this would have run for 50 minutes
        raise AssertionError("the run started")

    monkeypatch.setattr(module, "prepare", never)
    code, err = exits(["simulate", "--M", "1000000", "--out", tmp_path / "r.nc"], capsys)
    assert code == 2
    assert (
        "error: refused before any work: simulate(T=2.0, dt=1e-05) (2e5 steps ≈ 22.2 min at "
        "6e6 steps/s of M = 25 nodes, 2e11 node-steps (M = 1000000 nodes × steps), 153 MiB of "
        "memory) exceeds max_node_steps_per_point = 2.5e10 (estimated 2e11)" in err
    )
    assert "--limit max_node_steps_per_point=2e11" in err
    monkeypatch.undo()
    bound = {"max_node_steps_per_point": 1000 * 50}  # 1000 steps of 50 nodes
    assert sweep.simulate(T=0.01, dt=1e-5, M=50, limits=bound).attrs["steps"] == 1000
    with pytest.raises(limits.LimitError, match=r"max_node_steps_per_point = 5e4 \(estimated "
                       r"5\.1e4\)"):  # fmt: skip
        sweep.simulate(T=0.01, dt=1e-5, M=51, limits=bound)
    with pytest.raises(limits.LimitError, match=r"3 lanes\), .* \(estimated 1\.5e5\)"):
        sweep.simulate(T=0.01, dt=1e-5, M=50, lyapunov_count=2, limits=bound)


def test_sweep_limits_count_nodes_times_steps():
    grid = {"omega": {"start": 5.0, "stop": 120.0, "num": 47}, "m": [0.1, 1.0, 10.0]}
    spec = make_spec(grid, {}, {"M": 25})
    assert spec.estimate.node_steps == spec.estimate.point_steps * 25 * 2  # 2 lanes
    with pytest.raises(limits.LimitError) as refused:
        make_spec(grid, {}, {"M": 100_000})
    text = str(refused.value)
    assert "node-steps (M = 100000 nodes × steps × 2 lanes)" in text
    assert "exceeds max_node_steps = 2.5e13 (estimated " in text
    assert "--limit max_node_steps=" in text and "--limit max_node_steps_per_point=" in text


# --- workers gone --------------------------------------------------------------------------

# chunks after the first wait here until the test lets them go (the kill lands meanwhile)
RELEASE = threading.Event()


def first_chunk_then_wait(spec_json, start, stop, token):
    """``compute_chunk`` whose chunks after the first wait for RELEASE (module level: the
    in-process worker finds it by name)."""
    if start > 0:
        RELEASE.wait(60)
    return compute_chunk(spec_json, start, stop, token)


def test_a_sweep_whose_workers_are_all_gone_says_so_and_exits(tmp_path, client, reference,
                                                              monkeypatch):  # fmt: skip
    """every dask worker killed mid-sweep left the sweep without a message and
    without progress (it waited for ever for a worker). Now, within the scheduler timeout,
    a SweepError says so, the finished chunk is kept, and a rerun resumes to the clean
    result."""
    from distributed import Client, LocalCluster

    monkeypatch.setattr(dispatch, "compute_chunk", first_chunk_then_wait)
    store = tmp_path / "maps.nc"
    outcome = {}
    cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                           dashboard_address="127.0.0.1:0",
                           worker_dashboard_address="127.0.0.1:0")  # fmt: skip
    try:
        with Client(cluster) as doomed:

            def sweep_there():
                try:
                    run(store, doomed, timeout=2.0)
                except BaseException as err:  # noqa: BLE001 (the test reports it)
                    outcome["error"] = err

            worker = threading.Thread(target=sweep_there, daemon=True)
            worker.start()
            deadline = time.time() + 60
            while not list(parts_of(store).glob("chunk-*.npz")) and time.time() < deadline:
                time.sleep(0.02)
            killed = time.perf_counter()
            for w in list(cluster.workers.values()):  # every worker, mid-sweep
                cluster.sync(w.close, executor_wait=False)
            worker.join(60)
            waited = time.perf_counter() - killed
            assert not worker.is_alive(), "the sweep still waits for a worker"
    finally:
        RELEASE.set()
        cluster.close()
    err = outcome.get("error")
    assert isinstance(err, sweep.SweepError), err
    # the timeout (2 s) and a poll each second: 2-4 s idle; under load up to ten times that
    assert 2.0 <= waited < 40.0
    assert str(err).startswith("the dask workers are gone: the scheduler at inproc://")
    assert "has had none for 2 s (the scheduler timeout) with chunks still to compute." in str(err)
    assert (
        f"The 1 of 3 chunks finished so far are kept in {str(parts_of(store))!r}; start "
        "workers (`dask worker inproc://" in str(err)
    )
    assert str(err).endswith(
        "and rerun the same command to resume, or pass a longer timeout (--timeout) to wait "
        "for them"
    )
    assert len(list(parts_of(store).glob("chunk-*.npz"))) == 1 and not store.exists()
    monkeypatch.undo()
    xr.testing.assert_identical(clean(run(store, client)), reference)
