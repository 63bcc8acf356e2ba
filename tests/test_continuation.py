"""Attractor-aware sweeps: continuation carrying the state, states in and out, any parameter
as an axis, steady-state transients (numerics §10).

The hysteresis case: a heavy slider (m = 1e4, so the stops barely move), soft stops
(κ = 3e3), light damping (d = 2.5e-3) and a small drive (E = 0.02), across the first
resonance (ω₁ = 60.8 without contact). Off resonance the tip never reaches the gaps (0.1)
and both directions follow the one linear response; the impacting branch, reached going
up, hardens towards higher ω and survives to ω ≈ 86.8, while going down the response
jumps onto it only at ω ≈ 69.5. Its numbers were first found with a hand-written
continuation over ``kernels.point.single_run.advance`` (fixed 40-period transients): up 0.163281,
down
0.053094 at ω = 80.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import sweep
from kernels import status
from kernels.step.constants import first_mode
from sweep.engine import dispatch
from sweep.engine.scheduler import local_client
from sweep.single_run.point_run import SUMMARIES
from sweep.store.lineage import RUN_ATTRIBUTES
from tests.conftest import dense_H, failing_first_chunk
from tests.test_scenarios import load

# the case as scripts/hysteresis_continuation.py runs it (and the README shows it)
CASE = load(Path(__file__).parents[1] / "scripts" / "hysteresis_continuation.py")
OMEGA, FIXED, NUMERICS, BOTH = CASE.GRID["omega"], CASE.FIXED, CASE.NUMERICS, CASE.CONTINUATION
WINDOW = (72.0, 84.0)  # where up and down differ by more than 30 %


def continuation_run(store, **kw):
    kw.setdefault("chunk_size", 1)  # a task per line: the two lines on both workers
    return sweep.run(
        {"omega": OMEGA}, FIXED, NUMERICS, store=store, continuation=BOTH, progress=False, **kw
    )


def without_history(ds: xr.Dataset) -> xr.Dataset:
    ds = ds.load()
    ds.close()  # in memory now: the file is free for the next reader
    for name in RUN_ATTRIBUTES:  # the time it ran: all else is the file's identity
        ds.attrs.pop(name)
    return ds


@pytest.fixture(scope="module")
def hysteresis(tmp_path_factory):
    store = tmp_path_factory.mktemp("hyst") / "hyst.nc"
    ds = without_history(continuation_run(store))
    return store, ds


def curves(ds):
    amp = ds.tip_amplitude.squeeze(("m", "kappa", "d"))
    return amp.sel(direction="up").values, amp.sel(direction="down").values


def test_up_and_down_differ_inside_the_hysteresis_window_only(hysteresis):
    _, ds = hysteresis
    assert ds.tip_amplitude.dims == ("omega", "m", "kappa", "d", "direction")
    assert list(ds.direction.values) == ["up", "down"]
    assert (ds.status.values == status.OK).all()
    up, down = curves(ds)
    rel = np.abs(up - down) / np.maximum(up, down)
    inside = (OMEGA >= WINDOW[0]) & (OMEGA <= WINDOW[1])
    assert rel[inside].min() > 0.30  # 0.422 at ω = 72
    assert rel[~inside].max() < 0.02  # 4.3e-6
    assert (up[inside] > down[inside]).all()  # the impacting branch is the upper one
    i80 = int(np.flatnonzero(OMEGA == 80.0)[0])
    assert up[i80] == pytest.approx(0.163281, rel=1e-4)  # the hand-written continuation's
    assert down[i80] == pytest.approx(0.053094, rel=1e-4)
    # the impacting branch hits the stops; the linear one does not
    impacts = ds.impacts_per_period.squeeze(("m", "kappa", "d"))
    assert (impacts.sel(direction="up").values[inside] > 0).all()
    assert (impacts.sel(direction="down").values[inside] == 0).all()


def test_hand_carried_runs_reproduce_the_up_line_bit_for_bit(hysteresis):
    """sweep.simulate, each run started from the last one's Dataset: the same numbers."""
    _, ds = hysteresis
    up = ds.squeeze(("m", "kappa", "d")).sel(direction="up")
    state = None
    for j, omega in enumerate(OMEGA):
        point = up.isel(omega=j)
        dt = float(point.time_step)
        steps = round(2 * math.pi / omega / dt)
        used = int(point.transient_periods_used)
        run = sweep.simulate(
            omega=float(omega),
            **FIXED,
            T=(used + NUMERICS["record_periods"]) * steps * dt,
            dt=dt,
            output_dt=dt,
            energy=False,
            initial_state=state,
        )
        assert run.attrs["start"] == ("rest" if j == 0 else "restarted at drive phase 0")
        window = run.tip.values[used * steps + 1 :]
        assert 0.5 * (window.max() - window.min()) == float(point.tip_amplitude)
        np.testing.assert_array_equal(run.final_u.values, point.final_u.values)
        assert float(run.final_contact_force) == float(point.final_contact_force)
        state = run


def test_the_two_branches_coexist(hysteresis):
    """At ω = 76 each direction's state, run 100 more periods, keeps its amplitude."""
    store, ds = hysteresis
    for direction in ("up", "down"):
        point = sweep.point(store, omega=76.0, direction=direction)
        dt = float(point.time_step)
        steps = round(2 * math.pi / 76.0 / dt)
        longer = sweep.simulate(
            omega=76.0, **FIXED, T=100 * steps * dt, dt=dt, output_dt=dt, initial_state=point
        )
        assert longer.attrs["start"] == "continued"
        tip = longer.tip.values[-20 * steps :]
        assert 0.5 * np.ptp(tip) == pytest.approx(float(point.tip_amplitude), rel=1e-4)


def test_continuation_is_bitwise_invariant_to_chunks_and_workers(hysteresis, tmp_path):
    _, reference = hysteresis
    with local_client(1) as client:  # one worker, both lines in one task
        ds = continuation_run(tmp_path / "one.nc", chunk_size=100, scheduler=client)
    # history records the call as made, not the chunk size rounded up to whole lines
    assert "chunk_size=100," in ds.attrs["history"]
    xr.testing.assert_identical(without_history(ds), reference)


def test_a_continuation_sweep_resumes_to_the_same_file(hysteresis, tmp_path, monkeypatch):
    _, reference = hysteresis
    real = dispatch.compute_chunk
    monkeypatch.setattr(dispatch, "compute_chunk", failing_first_chunk(real))
    with pytest.warns(RuntimeWarning, match=r"1 of 2 chunk\(s\) failed"):
        failed = continuation_run(tmp_path / "r.nc").load()
    assert (failed.status.sel(direction="up") == status.TASK_FAILED).all()
    monkeypatch.setattr(dispatch, "compute_chunk", real)
    xr.testing.assert_identical(without_history(continuation_run(tmp_path / "r.nc")), reference)


def test_point_reproduces_the_file(hysteresis):
    store, ds = hysteresis
    for omega, direction in ((76.0, "down"), (40.0, "up"), (120.0, "down"), (44.0, "up")):
        run = sweep.point(store, omega=omega, direction=direction)
        file = ds.sel(omega=omega, direction=direction).squeeze(("m", "kappa", "d"))
        names = [n for n in SUMMARIES if n in file]  # those this sweep's numerics write
        assert "lyapunov" in names
        for name in (*names, "final_u", "final_v", "final_a", "final_x", "final_xdot"):
            np.testing.assert_array_equal(run[name].values, file[name].values, err_msg=name)
        first = (omega, direction) in ((40.0, "up"), (120.0, "down"))
        assert run.attrs["started_from"] == (
            "its own initial state" if first else "the previous point's state"
        )
        assert run.tip.attrs["units"] == "1" and run.period.attrs["long_name"]
    with pytest.raises(ValueError, match=r"omega = 61.0 is not on the grid; its values: \[40.0, "):
        sweep.point(store, omega=61, direction="up")
    with pytest.raises(ValueError, match=r"direction must be one of \['up', 'down'\] .*None"):
        sweep.point(store, omega=76.0)
    with pytest.raises(ValueError, match=r"omega must be given: this sweep has 21 values"):
        sweep.point(store, direction="up")
    with pytest.raises(ValueError, match=r"unknown axis name\(s\) \['E'\] for this sweep"):
        sweep.point(store, omega=76.0, E=0.02, direction="up")


def test_point_of_a_file_that_is_not_a_sweep(tmp_path, warm_simulate):
    with pytest.raises(ValueError, match=r"store must be an existing sweep file .*nothing.nc"):
        sweep.point(tmp_path / "nothing.nc", omega=1.0)
    junk = tmp_path / "junk.nc"
    junk.write_bytes(b"not netCDF at all")
    with pytest.raises(ValueError, match=r"junk.nc' cannot be read as netCDF"):
        sweep.point(junk, omega=1.0)
    run = tmp_path / "run.nc"
    warm_simulate(T=1e-3, dt=1e-4, output_dt=1e-4).to_netcdf(run)
    with pytest.raises(ValueError, match=r"run.nc' is not a sweep file of this version"):
        sweep.point(run, omega=1.0)


def test_cli_reruns_a_point_from_the_file(hysteresis, tmp_path):
    store, ds = hysteresis
    out, png = tmp_path / "p.nc", tmp_path / "p.png"
    cmd = [sys.executable, "-m", "sweep", "simulate", "--from", str(store)]
    proc = subprocess.run(
        [*cmd, "--at", "omega=76", "--direction", "down", "--out", str(out), "--plot", str(png)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    with xr.open_dataset(out) as run:
        file = ds.sel(omega=76.0, direction="down").squeeze(("m", "kappa", "d"))
        assert float(run.tip_amplitude) == float(file.tip_amplitude)
    assert png.stat().st_size > 5000
    proc = subprocess.run(
        [*cmd, "--at", "omega=76", "--omega", "3"], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "--omega cannot be combined with --from" in proc.stderr


def test_response_plot_shows_both_directions(hysteresis, tmp_path):
    from sweep.figures import maps as maps_plot

    store, ds = hysteresis
    fig = maps_plot.response_curves(ds)
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert labels == ["m = 10000, up", "m = 10000, down"]
    written = maps_plot.default_figures(ds, tmp_path / "hyst.nc")
    assert [p.name for p in written] == [
        "hyst_resonance.png",
        "hyst_spectral.png",
        "hyst_regime.png",
        "hyst_lyapunov.png",
        "hyst_response.png",
    ]


# --- states in and out -------------------------------------------------------------------
RUN = dict(omega=30.0, E=0.2, m=0.5, kappa=1e5, d=0.01, g1=0.02, g2=0.03, dt=1e-5)
SIGNALS = ("tip", "tip_velocity", "slider", "slider_velocity", "contact_force", "support")


@pytest.mark.parametrize(
    "scheme,forcing",
    [("monolithic", "consistent"), ("staggered", "consistent"), ("monolithic", "paper")],
)
def test_a_run_continued_is_bitwise_the_longer_run(warm_simulate, scheme, forcing):
    kw = dict(RUN, scheme=scheme, forcing=forcing, output_dt=1e-4, energy=True)
    whole = sweep.simulate(**kw, T=0.3)
    first = sweep.simulate(**kw, T=0.1003)  # 10030 steps: not a multiple of the phase resync
    rest = sweep.simulate(**kw, T=0.1997, initial_state=first)
    assert int(whole.n_impacts) > 3
    assert int(first.final_step) == 10030 and rest.attrs["start"] == "continued"
    for name in (*SIGNALS, "support_work", "viscous_dissipation", "kinetic_energy"):
        np.testing.assert_array_equal(
            rest[name].values[1:], whole[name].values[1004:], err_msg=name
        )
    for name in ("final_u", "final_v", "final_a", "final_x", "final_xdot", "final_step"):
        np.testing.assert_array_equal(rest[name].values, whole[name].values, err_msg=name)
    # on the output grid of the run it continues when it is on it
    again = sweep.simulate(**kw, T=0.2, initial_state=sweep.simulate(**kw, T=0.1))
    np.testing.assert_array_equal(again.time.values, whole.time.values[1000:])


def test_initial_state_is_checked(warm_simulate):
    first = sweep.simulate(**RUN, T=0.01, output_dt=1e-3)
    with pytest.raises(
        ValueError, match=r"initial_state has M = 25 beam unknowns \(final_u\), this run has M = 20"
    ):
        sweep.simulate(**RUN, T=0.01, M=20, initial_state=first)
    with pytest.raises(ValueError, match=r"initial_state must be an xarray Dataset .* got dict"):
        sweep.simulate(**RUN, T=0.01, initial_state={"u": 0})
    with pytest.raises(ValueError, match=r"initial_state lacks \['final_a'\]"):
        sweep.simulate(**RUN, T=0.01, initial_state=first.drop_vars("final_a"))
    broken = first.copy(deep=True)
    broken["final_v"][3] = np.nan
    with pytest.raises(ValueError, match=r"initial_state has non-finite values in \['final_v'\]"):
        sweep.simulate(**RUN, T=0.01, initial_state=broken)
    # another ω restarts the drive at phase 0: only from a whole number of periods
    with pytest.raises(
        ValueError, match=r"ended at t = 0.01, 0.047746 drive periods of its omega = 30.0"
    ):
        sweep.simulate(**dict(RUN, omega=31.0), T=0.01, initial_state=first)
    period = 2 * math.pi / 30.0
    whole = sweep.simulate(**dict(RUN, dt=period / 2000), T=period, output_dt=period / 20)
    moved = sweep.simulate(**dict(RUN, omega=31.0), T=0.01, initial_state=whole)
    assert moved.attrs["start"] == "restarted at drive phase 0" and moved.time.values[0] == 0.0
    with pytest.raises(ValueError, match=r"needs forcing = 'consistent'"):
        sweep.simulate(**dict(RUN, omega=31.0), T=0.01, forcing="paper", initial_state=whole)


def test_first_mode_start(warm_simulate):
    M = 25
    w, V = np.linalg.eig(dense_H(M))
    j = int(np.argmin(np.abs(w)))
    np.testing.assert_allclose(first_mode(M), V[:, j].real / V[0, j].real, rtol=0, atol=1e-11)
    omega1 = math.sqrt(-w[j].real * 300.0)
    assert omega1 == pytest.approx(60.817, abs=1e-3)  # numerics §6
    # free vibration in the first mode: u0 cos ω₁t, no drive, no damping, no contact
    period = 2 * math.pi / omega1
    free = dict(E=0.0, d=0.0, g1=1.0, g2=1.0, u0=0.01, dt=period / 4000, output_dt=period / 4)
    run = sweep.simulate(**free, T=period)
    np.testing.assert_allclose(run.tip.values, 0.01 * np.array([1, 0, -1, 0, 1]), atol=2e-5)
    assert run.attrs["start"] == "first mode shape"
    kicked = sweep.simulate(**dict(free, u0=0.0, v0=0.5), T=period)
    assert float(kicked.tip_velocity[0]) == 0.5
    np.testing.assert_allclose(kicked.tip.values[1], 0.5 / omega1, rtol=1e-3)
    with pytest.raises(ValueError, match=r"u0 must be finite, got nan"):
        sweep.simulate(u0=float("nan"))
    with pytest.raises(ValueError, match=r"put the initial tip u\(0,0\) = u0 outside the stops"):
        sweep.simulate(u0=0.2)


# --- any parameter as an axis; basins ---------------------------------------------------------
def test_initial_state_axes_give_a_basin_map(tmp_path):
    """At ω = 80, inside the hysteresis window, starts in the first mode shape land on
    either branch: the two amplitudes of the continuation, and nothing else."""
    from sweep.figures import maps as maps_plot

    grid = {"omega": [80.0], "u0": [-0.08, 0.0, 0.08], "v0": [-10.0, 0.0, 10.0]}
    ds = sweep.run(grid, FIXED, NUMERICS, store=tmp_path / "b.nc", progress=False)
    assert ds.tip_amplitude.dims == ("omega", "m", "kappa", "d", "u0", "v0")
    amp = ds.tip_amplitude.squeeze(("omega", "m", "kappa", "d")).values
    assert amp[1, 1] == pytest.approx(0.053094, rel=1e-4)  # from rest: the linear branch
    high = np.isclose(amp, 0.16328, rtol=1e-3)
    low = np.isclose(amp, 0.053094, rtol=1e-4)
    assert (high | low).all() and high.any() and low.any()
    fig = maps_plot.basin_map(ds, variable="tip_amplitude")
    assert fig.axes[0].get_xlabel() == "u₀ [1]" and fig.axes[0].get_ylabel() == "v₀ [1]"
    fig = maps_plot.basin_map(ds, variable="period")  # the period map's categorical colours
    labels = [t.get_text() for t in fig.axes[1].get_yticklabels()]
    assert labels[:3] == ["n/a", "none", "1"]
    # by default by attractor: the two amplitudes are two attractors, with their shares
    fractions = ds.basin_fraction.squeeze().values
    shares = sorted([high.mean(), low.mean()], reverse=True)
    np.testing.assert_allclose(fractions[:2], shares, rtol=0, atol=1e-12)
    labels = ds.attractor_label.squeeze(("omega", "m", "kappa", "d")).values
    assert set(labels[high].tolist()) != set(labels[low].tolist())


def test_any_parameter_is_an_axis_in_the_order_given(tmp_path):
    grid = {"a2": [250.0, 300.0], "E": [0.01, 0.02], "omega": [30.0]}
    numerics = {
        "transient_periods": 2,
        "record_periods": 2,
        "samples_per_period": 16,
        "max_order": 4,
    }
    ds = sweep.run(grid, {"d": 0.01}, numerics, store=tmp_path / "a.nc", progress=False)
    assert ds.tip_amplitude.dims == ("omega", "m", "kappa", "d", "a2", "E")
    assert ds.E.attrs["long_name"] == "drive amplitude E"
    amp = ds.tip_amplitude.squeeze(("omega", "m", "kappa", "d")).values
    np.testing.assert_allclose(amp[:, 1] / amp[:, 0], 2.0, rtol=1e-6)  # linear in E: no contact
    assert ds.resonance_omega.dims == ("m", "kappa", "d", "a2", "E", "peak")


@pytest.mark.parametrize(
    "continuation,match",
    [
        (
            {"axis": "q"},
            r"continuation axis must be one of the grid's axes "
            r"\['omega', 'm', 'kappa', 'd'\], got 'q'",
        ),
        (
            {"axis": "m"},
            r"continuation axis m has one value \(\[1.0\]\); a continuation needs an axis of "
            r"at least two",
        ),
        (
            {"axis": "omega", "direction": "sideways"},
            r"continuation direction must be one of \['both', 'down', 'up'\], got 'sideways'",
        ),
        (
            {"axis": "omega", "speed": 1},
            r"continuation takes axis and direction .* got keys \['axis', 'speed'\]",
        ),
        ("omega", r"continuation must be a mapping"),
    ],
)
def test_bad_continuation_is_refused(tmp_path, continuation, match):
    with pytest.raises(ValueError, match=match):
        sweep.run({"omega": [30.0, 40.0]}, store=tmp_path / "x.nc", continuation=continuation)
    assert not list(tmp_path.iterdir())


def test_continuation_of_the_paper_variant_is_refused(tmp_path):
    with pytest.raises(ValueError, match=r"continuation needs forcing = 'consistent'"):
        sweep.run(
            {"omega": [30.0, 40.0]},
            numerics={"forcing": "paper"},
            store=tmp_path / "x.nc",
            continuation={"axis": "omega"},
        )


# --- steady state ----------------------------------------------------------------------
def test_the_transient_grows_until_the_strobe_repeats(tmp_path, caplog):
    """A damped point stops growing its transient at the first block whose stroboscopic
    samples repeat within steady_tol (checked here from a plain run); an undamped one never
    settles, is said so and is not called periodic."""
    grid = {"omega": [30.0], "d": [0.0, 0.02]}
    numerics = {"transient_periods": 5, "record_periods": 4, "max_transient_periods": 60}
    fixed = {"E": 0.02}  # no contact: the tip stays well inside the gaps
    with caplog.at_level("WARNING", logger="sweep"):
        ds = sweep.run(grid, fixed, numerics, store=tmp_path / "s.nc", progress=False)
    point = ds.squeeze(("omega", "m", "kappa"))
    used, steady, period = (point[n].values for n in ("transient_periods_used", "steady", "period"))
    assert list(steady) == [0, 1] and list(period) == [0, 1]
    assert used[0] == 60 and 5 <= used[1] < 60 and used[1] % 5 == 0
    assert "1 of 2 points had not settled after max_transient_periods = 60" in caplog.text
    # the check, from a plain run of the damped point
    dt = float(point.time_step[1])
    steps = round(2 * math.pi / 30.0 / dt)
    run = sweep.simulate(
        omega=30.0, d=0.02, **fixed, T=int(used[1]) * steps * dt, dt=dt, output_dt=dt, energy=False
    )
    tip, vel, gap = run.tip.values, run.tip_velocity.values, (run.tip - run.slider).values

    def repeats(last: int) -> bool:
        block = slice((last - 5) * steps, last * steps + 1)
        scale = max(np.ptp(tip[block][1:]), 1e-12)
        strobe = np.stack([tip, vel / 30.0, gap], axis=1)[
            (last - 5) * steps : last * steps + 1 : steps
        ]
        return bool(np.all(np.abs(np.diff(strobe[2:], axis=0)) <= 1e-6 * scale))

    assert repeats(int(used[1]))
    assert int(used[1]) == 5 or not repeats(int(used[1]) - 5)


def test_cli_runs_a_continuation_from_toml(tmp_path):
    toml = tmp_path / "c.toml"
    toml.write_text(
        "[grid]\nomega = [50.0, 60.0, 70.0]\nu0 = [0.0, 0.05]\n[fixed]\nE = 0.02\nd = 0.01\n"
        "[numerics]\ntransient_periods = 2\nrecord_periods = 2\nsamples_per_period = 16\n"
        'max_order = 4\n[continuation]\naxis = "omega"\ndirection = "down"\n'
    )
    out = tmp_path / "c.nc"
    cmd = [sys.executable, "-m", "sweep", "run", str(toml), "--out", str(out), "--no-progress"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    with xr.open_dataset(out) as ds:
        assert ds.tip_amplitude.dims == ("omega", "m", "kappa", "d", "u0", "direction")
        assert list(ds.direction.values) == ["down"]
        assert ds.attrs["continuation_axis"] == "omega"
    assert (tmp_path / "c_response.png").stat().st_size > 5000
    toml.write_text(toml.read_text().replace('axis = "omega"', 'axis = "kappa"'))
    proc = subprocess.run([*cmd, "--overwrite"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "continuation axis kappa has one value ([10000.0])" in proc.stderr
