"""Periodic orbits as objects (numerics §13): ``find_orbit``, ``continue_orbit``
and the bifurcations on a branch, each checked against something the orbit code does not
compute: long runs of ``simulate``, the exponential of the linear ODE's matrix, and where
the up/down continuation sweeps jump."""

import math

import numpy as np
import pytest
import xarray as xr

import sweep
from kernels import PARAM
from sweep import params
from sweep.orbits import continuation as branch
from sweep.orbits.branches import continue_orbit
from sweep.orbits.orbit import find_orbit
from sweep.periodic import stiff_steps
from sweep.variables.flags import BIFURCATIONS
from tests.conftest import semi_discrete_matrix

# two stops at g = 0 act as one linear spring κ(u₀ − x) (numerics §13)
LINEAR = {"g1": 0.0, "g2": 0.0, "m": 1.0, "kappa": 1e4, "d": 0.01, "E": 0.05}
# stops never reached: a free slider
FREE = {"g1": 10.0, "g2": 10.0, "m": 1.0, "kappa": 1e4, "d": 0.01, "E": 0.05}
# the README's hysteresis window: a heavy slider, soft stops (tests/test_continuation.py)
HYSTERESIS = {"E": 0.02, "kappa": 3e3, "d": 2.5e-3, "m": 1e4}
# the first period doubling of the cascade (period 1 → 2 → 4 as ω falls)
CASCADE = {"E": 0.2, "kappa": 1e5, "d": 0.01, "m": 1.0}


def flags(ds, name):
    return [float(ds.omega[i]) for i in np.nonzero(ds.bifurcation.values == branch.FLAG[name])[0]]


@pytest.fixture(scope="module")
def linear():
    return continue_orbit({**LINEAR, "omega": 40.0}, "omega", 80.0)


@pytest.fixture(scope="module")
def hysteresis():
    # from the impacting branch at ω = 66 (launched upwards), up to 95: through the fold
    # at the top of the window, back down the unstable branch, round the second fold and
    # across the grazing point onto the non-impacting branch
    return continue_orbit({**HYSTERESIS, "omega": 66.0, "v0": 12.0}, "omega", 95.0, max_points=400)


@pytest.fixture(scope="module")
def cascade():
    # to 100: the branch's step count (1536 a period) is that of the README's case; at the
    # 1280 of a range ending at 112 the period-2 branch's first points meet the discrete
    # map's jumps at nearly every step (numerics §13) and crawl
    return continue_orbit({**CASCADE, "omega": 122.0}, "omega", 100.0)


def run_from(ds, i, periods):
    """``simulate`` from point i's orbit state for whole periods at the branch's own step,
    sampled every step: an independent run, not the orbit code's map."""
    omega = float(ds.omega[i])
    steps = int(ds.attrs["steps_per_period"])
    dt = 2 * math.pi / omega / steps
    state = xr.Dataset(
        {
            "final_u": ("node", ds.orbit_u.values[i]),
            "final_v": ("node", ds.orbit_v.values[i]),
            "final_a": ("node", ds.orbit_a.values[i]),
            "final_x": ds.orbit_x[i].values,
            "final_xdot": ds.orbit_xdot[i].values,
            "final_xddot": ds.orbit_xddot[i].values,
            "final_contact_force": ds.orbit_contact_force[i].values,
        }
    )
    model = {k: float(ds.attrs[k]) for k in ("E", "m", "kappa", "d", "g1", "g2", "a2")}
    # at the orbit's own member of the HHT family (α = 0, numerics §13): the same map
    run = sweep.simulate(
        omega=omega,
        **model,
        T=periods * steps * dt,
        dt=dt,
        output_dt=dt,
        initial_state=state,
        alpha=float(ds.attrs["alpha"]),
    )
    return run.tip.values, steps


def test_linear_branch_is_the_long_runs_and_the_odes_multipliers(linear):
    assert linear.attrs["termination"].startswith("reached omega = 80")
    assert (linear.bifurcation == 0).all() and (linear.stable == 1).all()
    assert (linear.neutral_multipliers == 0).all()  # always in contact: the slider is bound
    assert float(linear.newton_residual.max()) <= 1e-10
    steps = int(linear.attrs["steps_per_period"])
    for i in np.linspace(0, linear.sizes["point"] - 1, 5).astype(int):
        omega = float(linear.omega[i])
        dt = 2 * math.pi / omega / steps
        # from rest, 300 periods: the slowest mode has decayed by e^-40
        run = sweep.simulate(omega=omega, **LINEAR, dt=dt, T=300 * steps * dt, output_dt=dt)
        tip = run.tip.values[-steps - 1 :]
        settled = 0.5 * (tip.max() - tip.min())
        assert abs(settled / float(linear.tip_amplitude[i]) - 1) < 1e-6
        # the monodromy of the linear ODE: exp(λT) of its matrix (written from the notes)
        rates = np.linalg.eigvals(semi_discrete_matrix(300.0, LINEAR["d"], LINEAR["kappa"], 1.0))
        exact = np.sort(np.abs(np.exp(rates * 2 * math.pi / omega)))[::-1][:4]
        assert np.allclose(linear.floquet_modulus.values[i, :4], exact, rtol=2e-3)


def test_find_orbit_from_a_settled_run_converges_at_once():
    ds = find_orbit({**LINEAR, "omega": 55.0})
    assert int(ds.orbit_status) == 0 and int(ds.period) == 1
    assert int(ds.newton_iterations) <= 3 and float(ds.newton_residual) <= 1e-10
    assert ds.tip.sizes["orbit_time"] == 257  # samples_per_period + 1, from phase 0
    assert ds.tip.values[0] == pytest.approx(ds.tip.values[-1], rel=1e-8)


def test_a_free_slider_is_a_neutral_family_never_a_fold():
    ds = continue_orbit({**FREE, "omega": 40.0}, "omega", 80.0)
    assert (ds.neutral_multipliers == 2).all()
    assert (ds.floquet_modulus[:, :2] == 1.0).all()
    assert (ds.stable == 1).all() and (ds.bifurcation == 0).all()
    assert float(ds.stop_excursion.max()) < -9.0  # clear of both stops
    # the family: the same orbit with the slider moved elsewhere is an orbit too
    tip, steps = run_from(ds, 3, 1)
    moved = ds.copy(deep=True)
    moved["orbit_x"][3] = 0.37
    tip_moved, _ = run_from(moved, 3, 1)
    assert np.array_equal(tip, tip_moved)


def test_the_hysteresis_branch_folds_where_the_sweeps_jump(hysteresis, tmp_path):
    folds, grazes = flags(hysteresis, "fold"), flags(hysteresis, "grazing")
    assert len(folds) == 2 and len(grazes) == 1, (folds, grazes)
    top, bottom = folds
    # README's up/down sweep: the upper branch lasts to ω ≈ 86.8, the lower one jumps at ≈ 69.5
    assert 86.5 < top < 86.9 and 69.3 < bottom < 69.6 and bottom < grazes[0] < 69.6
    up = sweep.run(
        {"omega": [80.0, 86.5, 86.9]},
        {**HYSTERESIS, "v0": 12.0},
        {"transient_periods": 40, "record_periods": 20},
        continuation={"axis": "omega", "direction": "up"},
        store=tmp_path / "up.nc",
        scheduler=None,
    )
    amp = up.tip_amplitude.squeeze().values.ravel()
    assert amp[1] > 0.15 and amp[2] < 0.06  # the jump brackets the located fold
    # below the grazing point the lower branch is gone: the down sweep has jumped
    down = sweep.run(
        {"omega": [69.3, 72.0]},
        HYSTERESIS,
        {"transient_periods": 40, "record_periods": 20},
        continuation={"axis": "omega", "direction": "down"},
        store=tmp_path / "down.nc",
        scheduler=None,
    )
    amp = down.tip_amplitude.squeeze().values.ravel()
    assert amp[1] < 0.09 and amp[0] > 0.12
    # between the folds the branch is unstable, outside stable; |μ| crosses 1 at each fold
    omega, stable = hysteresis.omega.values, hysteresis.stable.values
    i_top = int(np.argmin(abs(omega - top)))
    assert stable[i_top - 3] == 1 and stable[i_top + 3] == 0
    assert abs(float(hysteresis.floquet_modulus[i_top, 0]) - 1) < 1e-4
    # a fold is where the branch turns: no point of it beyond the located one (to 1e-7)
    i_bottom = int(np.nonzero(hysteresis.bifurcation.values == branch.FLAG["fold"])[0][1])
    assert omega[:i_bottom].max() <= top * (1 + 1e-7)
    # the grazing orbit's tip just reaches the stop: the linear response there (stops never
    # reached, a long run) plus the slider's offset is the gap
    i_graze = int(np.argmin(abs(omega - grazes[0])))
    assert omega[i_graze] == grazes[0]  # the located point is on the branch
    # the map is continuous but not smooth at a graze (numerics §13): the located orbit's
    # excursion depends on the corrector's path (2.3e-6 with chord steps, below 1e-6 with
    # DΦⁿ afresh at every step), within the reach's own 1e-5 below
    assert abs(float(hysteresis.stop_excursion[i_graze])) < 1e-5
    steps = int(hysteresis.attrs["steps_per_period"])
    dt = 2 * math.pi / grazes[0] / steps
    far = {**HYSTERESIS, "g1": 10.0, "g2": 10.0}
    run = sweep.simulate(omega=grazes[0], **far, dt=dt, T=400 * steps * dt, output_dt=dt)
    tip = run.tip.values[-steps - 1 :]
    reach = 0.5 * (tip.max() - tip.min()) + abs(float(hysteresis.orbit_x[i_graze]))
    assert abs(reach - 0.1) < 1e-5


def test_stable_orbits_hold_and_unstable_ones_are_left(hysteresis):
    stable = hysteresis.stable.values
    i_stable = int(np.nonzero(stable == 1)[0][5])
    unstable = np.nonzero(stable == 0)[0]
    i_unstable = int(unstable[np.argmax(hysteresis.floquet_modulus.values[unstable, 0])])
    assert float(hysteresis.floquet_modulus[i_unstable, 0]) > 1.1
    for i, holds in ((i_stable, True), (i_unstable, False)):
        tip, steps = run_from(hysteresis, i, 200)
        amp = float(hysteresis.tip_amplitude[i])
        drift = np.abs(tip[-steps - 1 :] - tip[: steps + 1]).max() / amp
        assert (drift < 1e-6) if holds else (drift > 1e-2), (i, drift)


def test_a_period_doubling_is_located_and_switched_to(cascade):
    doublings = flags(cascade, "period_doubling")
    # an exact piecewise-linear integrator of the semi-discrete ODE: 116.783 (numerics §13)
    assert len(doublings) == 1 and abs(doublings[0] - 116.783) < 0.01
    k = int(np.nonzero(cascade.bifurcation.values == branch.FLAG["period_doubling"])[0][0])
    mu = cascade.floquet_modulus.values[k] * np.exp(1j * cascade.floquet_argument.values[k])
    assert np.min(np.abs(mu + 1)) < 1e-4  # a real multiplier at −1
    assert cascade.stable.values[k - 2] == 1 and cascade.stable.values[k + 2] == 0
    doubled = continue_orbit(None, "omega", 100.0, from_bifurcation=cascade, point=k)
    assert doubled.attrs["period"] == 2
    omega = doubled.omega.values
    # its own doubling (period 2 → 4) where it loses stability
    (second,) = flags(doubled, "period_doubling")
    assert abs(second - 107.684) < 0.01  # the exact integrator's
    # stable from just past its birth (at the pitchfork itself its multiplier is 1)
    born = float(omega[0])
    assert (doubled.stable.values[(omega > second + 0.05) & (omega < born - 0.05)] == 1).all()
    assert (doubled.stable.values[omega < second - 0.05] == 0).all()
    # on the way down an inner turning point leaves a stop: one impact of the six in two
    # periods is gone (the kernel's own onset count), located as a grazing
    grazes = flags(doubled, "grazing")
    assert len(grazes) == 1 and 114.0 < grazes[0] < 115.0
    above = doubled.impacts_per_period.values[omega > grazes[0] + 0.01]
    below = doubled.impacts_per_period.values[(omega < grazes[0] - 0.01) & (omega > 110.0)]
    assert set(above) == {3.0} and set(below) == {2.5}
    i = int(np.argmin(abs(omega - 111.0)))  # a stable point of the period-2 branch
    # a period-2 orbit, not the period-1 one counted twice: a long run repeats after two
    # periods, not after one
    tip, steps = run_from(doubled, i, 200)
    last = tip[-2 * steps - 1 :]
    amp = float(doubled.tip_amplitude[i])
    assert np.abs(last[: steps + 1] - last[steps:]).max() / amp > 1e-3
    assert np.abs(tip[-2 * steps - 1 :] - tip[: 2 * steps + 1]).max() / amp < 1e-6
    # and on at the second doubling, onto the period-4 branch, with the numerics given there
    k2 = int(np.nonzero(doubled.bifurcation.values == branch.FLAG["period_doubling"])[0][0])
    finer = {"max_contact_resolution": 0.05}
    quad = continue_orbit(
        None, "omega", 100.0, from_bifurcation=doubled, point=k2, max_points=2, numerics=finer
    )
    assert quad.attrs["period"] == 4 and float(quad.newton_residual.max()) <= 1e-10
    assert quad.attrs["steps_per_period"] > doubled.attrs["steps_per_period"]
    assert float(quad.omega[0]) < second  # supercritical: born below the doubling
    tip, steps = run_from(quad, 0, 5)
    amp = float(quad.tip_amplitude[0])
    # a period-4 orbit: it repeats after four periods, not after two
    assert np.abs(tip[: 2 * steps + 1] - tip[2 * steps : 4 * steps + 1]).max() / amp > 1e-4
    assert np.abs(tip[: steps + 1] - tip[4 * steps : 5 * steps + 1]).max() / amp < 1e-6


def test_the_branch_file_is_cf_and_reads_back(cascade, tmp_path):
    path = tmp_path / "branch.nc"
    ds = continue_orbit({**CASCADE, "omega": 122.0}, "omega", 120.0, store=path)
    back = xr.load_dataset(path)
    assert back.attrs["axis"] == "omega" and back.attrs["Conventions"].startswith("CF")
    for name, var in back.data_vars.items():
        assert "long_name" in var.attrs, name
        assert "units" in var.attrs or "flag_meanings" in var.attrs, name
    assert back.bifurcation.attrs["flag_meanings"].split() == list(BIFURCATIONS)
    np.testing.assert_array_equal(back.tip_amplitude.values, ds.tip_amplitude.values)


def test_an_unconverged_newton_says_so(monkeypatch):
    from sweep.periodic import newton as orbit_newton

    start = find_orbit({**LINEAR, "omega": 55.0})
    monkeypatch.setattr(orbit_newton, "MAX_ITERATIONS", 0)
    far = xr.Dataset({f"final_{k}": start[f"orbit_{k}"] * 3.0 for k in ("u", "v", "a")})
    far.update(
        {
            "final_x": start.orbit_x,
            "final_xdot": start.orbit_xdot,
            "final_xddot": start.orbit_xddot,
            "final_contact_force": start.orbit_contact_force,
        }
    )
    ds = find_orbit({**LINEAR, "omega": 55.0}, period=1, initial_state=far)
    assert ds.orbit_status.attrs["flag_meanings"].split()[int(ds.orbit_status)] == "not_converged"
    assert float(ds.newton_residual) > 1e-10
    assert np.isnan(ds.orbit_u.values).all() and np.isnan(ds.tip_amplitude)
    assert "tip" not in ds  # no orbit's time series as if found


@pytest.mark.parametrize(
    "call, says",
    [
        (lambda: continue_orbit({"omega": 50.0}, "u0", 1.0), "axis must be one of"),
        (lambda: continue_orbit({"omega": 50.0}, "omega", 50.0), "stop must differ"),
        (lambda: continue_orbit({"omega": 50.0}, "omega", float("nan")), "omega must be finite"),
        (lambda: continue_orbit({"omega": 50.0}, "omega", -3.0), "omega must be > 0"),
        (lambda: continue_orbit({"omega": 50.0}, "omega", 60.0, max_points=1), "max_points"),
        (lambda: continue_orbit([50.0], "omega", 60.0), "start must be a mapping"),
        (lambda: find_orbit({"omega": 50.0}, period=0), "period must be None"),
        (lambda: find_orbit({"omega": 50.0}, period=10**9), "from 1 to 64"),
        (lambda: continue_orbit({"omega": 50.0}, "omega", 1e-3), "steps a drive period"),
        (lambda: find_orbit({"omega": 50.0}, numerics={"dt": 1e-9}), "steps a drive period"),
        (lambda: find_orbit({"omega": 50.0, "mass": 1.0}), "unknown model parameter"),
        (lambda: find_orbit({"omega": 50.0}, numerics={"scheme": "staggered"}), "monolithic"),
        (lambda: find_orbit({"omega": 50.0}, initial_state=3), "initial_state must be"),
        (
            lambda: continue_orbit(None, "omega", 60.0, from_bifurcation=xr.Dataset(), point=0),
            "from_bifurcation must be",
        ),
    ],
)
def test_bad_input_is_named(call, says):
    with pytest.raises(ValueError, match=says):
        call()


def test_a_point_without_a_period_doubling_cannot_be_switched(cascade):
    with pytest.raises(ValueError, match="period-doubling point"):
        continue_orbit(None, "omega", 112.0, from_bifurcation=cascade, point=0)


def test_the_orbit_command_writes_the_branch_and_plot_draws_it(tmp_path, capsys):
    from tests.adversary import exits

    out, png = tmp_path / "branch.nc", tmp_path / "branch.png"
    at = ["omega=122", "E=0.2", "kappa=1e5", "d=0.01", "m=1"]
    argv = ["orbit", "--at", *at, "--axis", "omega", "--to", "121", "--out", out, "--plot", png]
    code, err = exits(argv, capsys)
    assert code == 0, err
    assert png.stat().st_size > 10_000
    back = xr.load_dataset(out)
    assert back.attrs["axis"] == "omega" and "orbit --at" in back.attrs["history"]
    code, err = exits(["plot", out, "--out", tmp_path / "figs"], capsys)
    assert code == 0 and (tmp_path / "figs" / "branch_branch.png").is_file(), err
    one = tmp_path / "one.nc"
    code, err = exits(["orbit", "--at", *at, "--out", one], capsys)
    assert code == 0 and int(xr.load_dataset(one).orbit_status) == 0, err
    code, err = exits(["orbit", "--at", *at, "--axis", "omega", "--out", tmp_path / "x.nc"], capsys)
    assert code == 2 and "--axis and --to go together" in err
    code, err = exits(["orbit", "--at", "omega=x", "--out", tmp_path / "x.nc"], capsys)
    assert code == 2 and "--at omega must be a number" in err


def test_every_periodic_point_of_a_sweep_gets_its_orbit(tmp_path, capsys):
    from sweep.orbits.of_sweep import find_orbits
    from tests.adversary import exits

    store = tmp_path / "cascade.nc"
    maps = sweep.run(
        {"omega": [112.0, 116.0, 120.0]}, CASCADE, {"floquet": True}, store=store, scheduler=None
    )
    ds = find_orbits(store)
    assert ds.orbit_status.dims == maps.period.dims
    got = ds.floquet_modulus.isel(multiplier=0).values.ravel()
    # the sweep's own Newton (sweep.periodic.floquet, least squares in the physical norm) on the
    # same states: the same orbits, period 2 below the doubling at 116.78, 1 above; the same
    # multipliers, each from DΦⁿ taken at its converged orbit (with the sweep's taken at
    # Newton's start, 2e-5 away, they differed by 1.4e-5); the map is continuous where a
    # crossing passes a step end, its derivative not quite: 4e-7 between orbits 1e-11 apart
    np.testing.assert_array_equal(ds.period.values.ravel(), [2, 2, 1])
    np.testing.assert_allclose(got, maps.floquet_modulus.values.ravel(), rtol=2e-6)
    # no retry: the point's own step, or the finer one that holds the trapezoidal map's stiff
    # viscous modes below 1e-3 (period_map.stiff_steps, numerics §13)
    omega = maps.omega.values[:, None, None, None]
    steps = np.round(2 * math.pi / omega / maps.time_step.values)
    row = {**params.MODEL_DEFAULTS, **CASCADE}
    stiff = [
        stiff_steps(np.array([{**row, "omega": w}[n] for n in PARAM._fields]), 25, 1)
        for w in maps.omega.values
    ]
    expected = 2 * math.pi / omega / np.maximum(steps, np.array(stiff)[:, None, None, None])
    np.testing.assert_allclose(ds.time_step.values, expected, rtol=1e-12)
    assert (ds.orbit_status == 0).all() and (ds.stable == 1).all()
    assert float(ds.newton_residual.max()) <= 1e-10
    out = tmp_path / "orbits.nc"
    code, err = exits(["orbit", "--from", store, "--every", "--out", out], capsys)
    assert code == 0, err
    np.testing.assert_array_equal(xr.load_dataset(out).period.values, ds.period.values)
    code, err = exits(["orbit", "--every", "--out", tmp_path / "x.nc"], capsys)
    assert code == 2 and "give --from" in err


def test_the_orbit_command_starts_from_a_sweep_point(tmp_path, capsys):
    from tests.adversary import exits

    store = tmp_path / "hysteresis.nc"
    sweep.run(
        {"omega": [60.0, 64.0]},
        {**HYSTERESIS, "v0": 12.0},
        {"transient_periods": 40, "record_periods": 20},
        continuation={"axis": "omega", "direction": "up"},
        store=store,
        scheduler=None,
    )
    out = tmp_path / "orbit.nc"
    argv = ["orbit", "--from", store, "--at", "omega=64", "--direction", "up", "--out", out]
    code, err = exits(argv, capsys)
    assert code == 0, err
    ds = xr.load_dataset(out)
    # the sweep's point is on the impacting orbit: two impacts a period, one period
    assert int(ds.orbit_status) == 0 and int(ds.period) == 1
    assert float(ds.impacts_per_period) == 2.0 and ds.attrs["kappa"] == 3e3
    code, err = exits([*argv[:-2], "--out", tmp_path / "x.nc", "--at", "omega=63"], capsys)
    assert code == 2 and "not on the grid" in err
    # the heavy slider has not settled in 60 periods: no period stored, and that is said
    from sweep.cli.commands import main

    assert main([str(a) for a in [*argv[:-1], tmp_path / "p.nc"]]) == 0
    assert "the sweep point has no period (not settled)" in capsys.readouterr().out


def test_the_orbit_command_takes_a_sweep_points_period(tmp_path, capsys):
    from sweep.cli.commands import main

    store = tmp_path / "linear.nc"
    sweep.run({"omega": [55.0]}, LINEAR, store=store, scheduler=None)
    assert int(xr.load_dataset(store).period.squeeze()) == 1
    argv = ["orbit", "--from", store, "--at", "omega=55", "--out"]
    # the point's stored period is taken, and said; --period overrides it
    assert main([str(a) for a in [*argv, tmp_path / "p.nc"]]) == 0
    assert "period 1: the sweep point's (--period overrides it)" in capsys.readouterr().out
    assert int(xr.load_dataset(tmp_path / "p.nc").period) == 1
    assert main([str(a) for a in [*argv, tmp_path / "q.nc", "--period", "2"]]) == 0
    assert "period 2 (--period), where the sweep point's is 1" in capsys.readouterr().out
    assert int(xr.load_dataset(tmp_path / "q.nc").period) == 2


def test_several_branches_at_once_are_the_branches_one_by_one(cascade):
    starts = [{**CASCADE, "omega": 122.0}, {**CASCADE, "omega": 122.0, "d": 0.012}]
    together = sweep.continue_orbits(starts, "omega", 119.0, workers=2)
    alone = continue_orbit(starts[1], "omega", 119.0)
    np.testing.assert_array_equal(together[1].tip_amplitude.values, alone.tip_amplitude.values)
    np.testing.assert_array_equal(together[1].omega.values, alone.omega.values)
    assert together[0].attrs["d"] == 0.01 and together[1].attrs["d"] == 0.012
    with pytest.raises(ValueError, match="starts must be a non-empty list"):
        sweep.continue_orbits([], "omega", 119.0)
    with pytest.raises(ValueError, match="each start must be a mapping"):
        sweep.continue_orbits([3.0], "omega", 119.0)
