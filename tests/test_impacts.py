"""Impacts as events: ``simulate``'s ``impact`` dimension and the sweep's impact velocities.

Checked against an analytic first impact, against the run's own per-step record (every
event's onset, release, velocities and peak force), across kernel slices, and the sweep's
mean and max impact velocity against the events of the same point's run.
"""

import importlib
import math

import numpy as np
import pytest

import sweep
from sweep.spec.limits import run_memory

run_loop = importlib.import_module("sweep.single_run.kernel_loop")  # simulate's kernel loop

CHAOTIC = dict(omega=40.0, m=0.1, kappa=1e4, d=0.01)  # a long run: an impact a period


def first_omega(M: int = 25) -> float:
    """ω₁ of the discrete beam: √|λ₁| of a²ℍ, from a dense eigensolve (independent of the
    inverse iteration that shapes u0, v0)."""
    from tests.conftest import dense_H

    return math.sqrt(300.0 * np.abs(np.linalg.eigvals(dense_H(M))).min())


def test_first_impact_of_a_free_mode_is_the_analytic_one(warm_simulate):
    """No drive, no damping, the beam started in its first mode with tip velocity v0 =
    0.2 ω₁: u(0,t) = 0.2 sin ω₁t reaches the stop at g2 = 0.1 at t* = asin(½)/ω₁ with
    velocity 0.2 ω₁ cos(π/6), the slider at rest. The step that crosses the stop is split
    there (numerics §11): the time and the velocity at the crossing are the flow's to 1e-8."""
    w1 = first_omega()
    t_star, v_star = math.asin(0.5) / w1, 0.2 * w1 * math.cos(math.pi / 6)
    errors = []
    for dt in (1e-5, 5e-6, 2.5e-6):
        ds = warm_simulate(omega=10.0, E=0.0, d=0.0, v0=0.2 * w1, T=0.012, dt=dt, energy=False)
        assert ds.sizes["impact"] == 1 and int(ds.impact_stop[0]) == 1
        assert abs(float(ds.impact_slider_velocity[0])) < 1e-12  # at rest until the crossing
        assert abs(float(ds.impact_time[0]) - t_star) < 5e-9
        errors.append(abs(float(ds.impact_velocity[0]) - v_star) / v_star)
    # within 1e-8 at every step (the approach one step before the onset was 4e-5 off at the
    # finest): the located crossing's velocity, second order and below 4e-10 here
    assert max(errors) < 1e-8
    assert float(ds.impact_phase[0]) == pytest.approx(10.0 * float(ds.impact_time[0]))


@pytest.fixture(scope="module")
def every_step(warm_simulate):
    """A chattering run recorded at every step (output_dt = dt)."""
    dt = 1e-5
    return warm_simulate(**CHAOTIC, T=0.6, dt=dt, output_dt=dt, energy=False)


def test_events_agree_with_the_per_step_record(every_step):
    ds = every_step
    t, fc = ds.time.values, ds.contact_force.values
    onsets = np.flatnonzero((fc[:-1] == 0) & (fc[1:] != 0))  # the last free sample
    releases = np.flatnonzero((fc[:-1] != 0) & (fc[1:] == 0))  # the last contact sample
    assert ds.sizes["impact"] == int(ds.n_impacts) == onsets.size >= 10
    for j, n in enumerate(onsets):
        event = ds.isel(impact=j)
        assert t[n] < float(event.impact_time) <= t[n + 1]
        assert int(event.impact_stop) == (1 if fc[n + 1] > 0 else -1)
        # the velocities at the located crossing inside the step (numerics §11): the free
        # slider keeps its velocity up to there; the tip's is within the step's change
        xd = ds.slider_velocity.values[n : n + 2]
        assert abs(float(event.impact_slider_velocity) - xd[0]) <= 1e-9 * (abs(xd[0]) + 1.0)
        v = ds.tip_velocity.values[n : n + 2]
        assert abs(float(event.impact_tip_velocity) - v[0]) <= abs(v[1] - v[0])
        end = releases[releases > n]
        if end.size:
            m = end[0]
            assert float(event.impact_peak_force) == np.abs(fc[n + 1 : m + 1]).max()
            stop_at = float(event.impact_time) + float(event.impact_duration)
            assert t[m] <= stop_at <= t[m + 1]
        else:  # in contact at the run's end
            assert np.isnan(float(event.impact_duration))
    assert ds.impact_stop.attrs["flag_meanings"] == "lower upper"
    phase = np.mod(40.0 * ds.impact_time.values, 2 * np.pi)
    np.testing.assert_allclose(ds.impact_phase.values, phase, rtol=0, atol=1e-12)


def test_events_converge_with_the_step(every_step, warm_simulate):
    """The located crossings at Δt against those at Δt/4: the same impacts, at times 1e-6
    apart (a tenth of Δt) and velocities within 1e-4 of their size."""
    fine = warm_simulate(**CHAOTIC, T=0.6, dt=2.5e-6, output_dt=1e-3, energy=False)
    ds = every_step
    assert ds.sizes["impact"] == fine.sizes["impact"] >= 10
    np.testing.assert_allclose(ds.impact_time.values, fine.impact_time.values, rtol=0, atol=1e-6)
    v, v_fine = ds.impact_velocity.values, fine.impact_velocity.values
    np.testing.assert_allclose(v, v_fine, rtol=0, atol=1e-4 * np.abs(v_fine).max())
    np.testing.assert_array_equal(ds.impact_stop.values, fine.impact_stop.values)


def test_events_are_the_same_across_kernel_slices(every_step, warm_simulate, monkeypatch):
    """An event open at a slice's end is carried into the next: slices of 64 steps (events
    spanning many of them) give the events of one slice of 2^18, bitwise."""
    monkeypatch.setattr(run_loop, "SLICE_STEPS", 64)
    monkeypatch.setattr(run_loop, "EVENT_ROWS", 34)
    sliced = warm_simulate(**CHAOTIC, T=0.6, dt=1e-5, output_dt=1e-5, energy=False)
    names = [v for v in every_step.data_vars if v.startswith("impact")]
    assert len(names) == 8
    for name in names:
        np.testing.assert_array_equal(sliced[name].values, every_step[name].values)


def test_events_beyond_max_memory_are_counted_not_kept(warm_simulate):
    """A memory limit that leaves room for 3 events keeps the first 3 and says so."""
    kw = dict(CHAOTIC, T=1.0, dt=1e-5, output_dt=1e-3, energy=False)
    full = warm_simulate(**kw)
    room = run_memory(1001, 12, 25) + 3.5 * 48  # the samples, and 3.5 events' bytes
    with pytest.warns(RuntimeWarning, match=r"of \d+ impacts were not kept as events"):
        capped = warm_simulate(**kw, limits={"max_memory": room})
    assert capped.sizes["impact"] == 3 < full.sizes["impact"]
    assert int(capped.n_impacts) == int(full.n_impacts)
    for name in ("impact_time", "impact_velocity", "impact_peak_force"):
        np.testing.assert_array_equal(capped[name].values, full[name].values[:3])


def test_sweep_impact_velocities_are_those_of_the_points_events(tmp_path, warm_simulate):
    """The sweep's mean and max impact velocity over a point's window equal those of
    simulate's events in the same window (same Δt_p, transient and start), and a point
    without impacts has 0."""
    grid = {"omega": [10.0, 40.0], "m": [0.1], "kappa": [1e4], "d": [0.01], "E": [0.01, 0.2]}
    numerics = {"transient_periods": 4, "record_periods": 6, "max_transient_periods": 4}
    ds = sweep.run(grid, numerics=numerics, store=tmp_path / "i.nc")
    assert ds.mean_impact_velocity.attrs["long_name"].startswith("mean impact velocity")
    for omega in (10.0, 40.0):
        point = ds.sel(omega=omega, E=0.2).squeeze()
        dt, period = float(point.time_step), 2 * np.pi / omega
        run = warm_simulate(
            **dict(CHAOTIC, omega=omega), T=10 * period, dt=dt, output_dt=period, energy=False
        )
        assert run.attrs["time_step"] == dt
        start = 4 * period
        v = run.impact_velocity.values[run.impact_time.values > start]
        assert v.size == round(float(point.impacts_per_period) * 6) > 0
        assert float(point.max_impact_velocity) == v.max()
        assert float(point.mean_impact_velocity) == pytest.approx(v.mean(), rel=1e-12)
    quiet = ds.sel(E=0.01).squeeze()  # the tip never reaches the stops
    assert (quiet.impacts_per_period.values == 0).all()
    assert (quiet.mean_impact_velocity.values == 0).all()
    assert (quiet.max_impact_velocity.values == 0).all()


def test_no_impacts_gives_an_empty_impact_dimension(warm_simulate, tmp_path):
    ds = warm_simulate(E=0.01, T=0.5, dt=1e-4, energy=False)
    assert ds.sizes["impact"] == 0 and ds.impact_time.dtype == np.float64
    ds.to_netcdf(tmp_path / "quiet.nc")  # an empty dimension is written and read back
    import xarray as xr

    with xr.open_dataset(tmp_path / "quiet.nc") as back:
        assert back.sizes["impact"] == 0


def test_impact_map_of_a_sweep_point_and_of_a_run_file(tmp_path, warm_simulate):
    """``sweep plot --kind impact``: from a sweep file the point --sel names (rerun), its
    window's impacts drawn; from a simulate run's file its second half; bad uses refused."""
    from sweep.cli.commands import main
    from sweep.figures.basins import impact_map
    from sweep.single_run.point_run import point

    grid = {"omega": [40.0, 60.0], "m": [0.1], "kappa": [1e4], "d": [0.01]}
    numerics = {"transient_periods": 4, "record_periods": 6, "max_transient_periods": 4}
    store = tmp_path / "i.nc"
    ds = sweep.run(grid, numerics=numerics, store=store)
    assert main(["plot", str(store), "--kind", "impact", "--sel", "omega=40"]) == 0
    assert (tmp_path / "i_impact.png").stat().st_size > 5000
    run = point(store, omega=40.0)
    fig = impact_map(run)
    drawn = sum(len(line.get_xdata()) for line in fig.axes[0].get_lines())
    assert drawn == round(float(ds.impacts_per_period.sel(omega=40.0).squeeze()) * 6) > 0
    with pytest.raises(SystemExit, match="2"):  # which ω? refused, with the grid's values
        main(["plot", str(store), "--kind", "impact"])
    out = tmp_path / "run.nc"
    warm_simulate(**CHAOTIC, T=1.0, dt=1e-5, energy=False).to_netcdf(out)
    assert main(["plot", str(out), "--kind", "impact"]) == 0
    assert (tmp_path / "run_impact.png").stat().st_size > 5000
    with pytest.raises(SystemExit, match="2"):
        main(["plot", str(out), "--kind", "resonance"])
