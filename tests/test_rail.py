"""The slider's rail (Coulomb friction F_r, damper c_r, spring k_r) and the stops' damping c_s
(numerics §14), checked against closed forms that owe nothing to the kernel."""

import math

import numpy as np
import pytest

from kernels.lanes.pool import run_chunk_batched
from kernels.point import chunk as reduce
from sweep import params
from tests.test_batch import FIXED, assert_same, mixed_points, run

# the stiff-stop cases run at the sweep's step, under-resolved on purpose (numerics §8)
pytestmark = pytest.mark.filterwarnings("ignore:contact is under-resolved")

# stops far beyond the slider's reach and no drive: the slider alone on its rail
ALONE = dict(g1=50.0, g2=50.0, E=0.0, d=0.0, m=1.0)


def coulomb_oscillator(t, x0, w, a):
    """x, ẋ of m ẍ = −k x − F sign ẋ from rest at x0 (ω² = k/m, a = F/k): half-cycles of π/ω
    about the centres ±a, each turning point 2a nearer 0, until one lies within ±a, where the
    slider sticks for ever."""
    x, start = x0, 0.0
    while abs(x) > a:
        centre = a if x > 0 else -a
        if t < start + math.pi / w:
            phase = w * (t - start)
            return centre + (x - centre) * math.cos(phase), -(x - centre) * w * math.sin(phase)
        x, start = 2 * centre - x, start + math.pi / w
    return x, 0.0


def test_sliding_to_rest_then_stuck_exactly(warm_simulate):
    # launched at 1 against F_r = 0.5: x = t − t²/4 to t = 2, then held at x = 1, ẋ = 0 exactly
    ds = warm_simulate(**ALONE, xdot0=1.0, F_r=0.5, T=3.0, dt=1e-4, output_dt=1e-3)
    t, x, xd = ds.time.values, ds.slider.values, ds.slider_velocity.values
    assert abs(x - np.where(t < 2.0, t - t * t / 4, 1.0)).max() < 1e-9
    assert (xd[t > 2.0 + 1e-4] == 0.0).all() and (x[t > 2.0 + 1e-4] == x[-1]).all()
    assert (xd[t < 2.0 - 1e-4] > 0.0).all()
    # one stick phase (an event, record.stick_event), from the velocity's zero at t = 2
    assert ds.sizes["stick"] == 1 and abs(ds.stick_time.values[0] - 2.0) < 1e-9
    assert ds.stick_position.values[0] == x[-1] and np.isnan(ds.stick_duration.values[0])
    assert ds.stick_peak_force.values[0] == 0.0  # nothing pushes it: no friction holds it
    assert float(ds.stick_fraction) == pytest.approx(1.0 / 3.0, abs=1e-9)


def test_stick_slip_against_the_closed_form(warm_simulate):
    # k_r = 100, F_r = 5 (a = 0.05) from x0 = 1.02: ten half-cycles, then stuck at 0.02
    kw = dict(ALONE, x0=1.02, k_r=100.0, F_r=5.0, T=4.0, output_dt=1e-3)
    errors = []
    for dt in (2e-4, 1e-4):
        ds = warm_simulate(**kw, dt=dt)
        t = ds.time.values
        ref = np.array([coulomb_oscillator(ti, 1.02, 10.0, 0.05) for ti in t])
        errors.append(abs(ds.slider.values - ref[:, 0]).max())
        assert abs(ds.slider_velocity.values - ref[:, 1]).max() < 4e-4 * dt / 1e-4 * 0.1
    assert errors[1] < 1e-6
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.1)  # second order, events too
    assert ds.slider.values[-1] == pytest.approx(0.02, abs=1e-9)
    assert ds.slider_velocity.values[-1] == 0.0
    # the turning points at |x| > a reverse without sticking: one stick phase, from t = π
    # (ten half-cycles of π/ω), held by the spring's k_r·0.02 = 2 against F_r = 5
    assert ds.sizes["stick"] == 1 and abs(ds.stick_time.values[0] - math.pi) < 1e-5
    assert ds.stick_position.values[0] == ds.slider.values[-1]
    assert ds.stick_peak_force.values[0] == pytest.approx(2.0, abs=1e-6)
    assert float(ds.stick_fraction) == pytest.approx((4.0 - math.pi) / 4.0, abs=1e-5)


def test_rail_spring_and_damper_frequency_and_exponents(warm_simulate):
    # no contact: the slider is a damped oscillator of its own, √(k_r/m) and −c_r/(2m)
    m, k_r, c_r = 2.0, 200.0, 0.4
    kw = dict(ALONE, d=0.01, m=m, x0=0.01, k_r=k_r, c_r=c_r, T=12.0, dt=1e-4, output_dt=1e-3)
    ds = warm_simulate(**kw, lyapunov_count=2)
    t, x = ds.time.values, ds.slider.values
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    crossings = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    w_d = math.sqrt(k_r / m - (c_r / (2 * m)) ** 2)
    assert np.diff(crossings).mean() == pytest.approx(2 * math.pi / w_d, rel=1e-5)
    decay = -c_r / (2 * m)
    envelope = np.log(abs(x[up[-1] : up[-1] + 40]).max() / abs(x[up[0] : up[0] + 40]).max())
    assert envelope / (t[up[-1]] - t[up[0]]) == pytest.approx(decay, rel=2e-2)
    # the free slider's neutral exponent 0 is gone: both leading exponents are the pair's,
    # over a window after the beam's own modes have died out (d ω₁²/2 ≈ 18 per unit time)
    # and the start vectors' share in them with it
    t = ds.lyapunov_time.values
    sums = ds.lyapunov_running.values * t[:, None]
    first = np.searchsorted(t, 2.0)
    lam = (sums[-1] - sums[first]) / (t[-1] - t[first])
    assert lam == pytest.approx([decay, decay], abs=1e-4)


@pytest.mark.parametrize("forcing", ["consistent", "paper"])
def test_energy_balance_closes_with_the_rail_and_damped_stops(warm_simulate, forcing):
    kw = dict(omega=10.0, E=0.2, m=1.0, kappa=1e4, d=0.01, T=2.0, dt=1e-5, forcing=forcing)
    rail = dict(F_r=0.3, c_r=0.5, k_r=20.0, c_s=2.0)
    ds = warm_simulate(alpha=0.0, **kw, **rail, energy=True)
    assert int(ds.n_impacts) >= 2
    work = float(ds.support_work[-1])
    # the rail's share, c_r ẋ² + F_r |ẋ| summed over the samples: a thousand times what the
    # balance may miss, so that it closes only with the rail's terms booked
    xd = ds.slider_velocity.values
    rail_loss = float(np.sum(rail["c_r"] * xd**2 + rail["F_r"] * abs(xd)) * 1e-3)
    assert rail_loss > 1e-3 * work
    # measured 2.2e-11 (consistent) and 1.8e-12 (paper): the trapezoidal rule's own balance
    assert abs(ds.energy_balance_error.values).max() < 1e-9 * work


def test_vanishing_rail_terms_tend_to_the_frictionless_run(warm_simulate):
    kw = dict(omega=30.0, E=0.2, m=0.1, kappa=1e5, d=0.001, T=0.3, dt=1e-4)
    plain = warm_simulate(**kw)
    assert int(plain.n_impacts) > 0
    tiny = warm_simulate(**kw, F_r=1e-12, c_r=1e-12, k_r=1e-12, c_s=1e-12)
    scale = abs(plain.tip.values).max()
    assert abs(tiny.tip.values - plain.tip.values).max() < 1e-8 * scale
    assert abs(tiny.slider.values - plain.slider.values).max() < 1e-8 * scale
    zeros = warm_simulate(**kw, F_r=0.0, c_r=0.0, k_r=0.0, c_s=0.0)
    np.testing.assert_array_equal(zeros.tip.values, plain.tip.values)


def test_damped_stop_never_pulls(warm_simulate):
    # a light slider launched at the tip: with c_s the stop's force is ≥ 0 on its side
    kw = dict(E=0.0, d=0.0, m=0.01, kappa=1e4, xdot0=-1.0, T=0.5, dt=1e-5, output_dt=1e-5)
    ds = warm_simulate(**kw, c_s=5.0, energy=True)
    s = ds.tip.values - ds.slider.values
    fc = ds.contact_force.values
    assert (fc[s > 0.1] >= 0.0).all() and (fc[s < -0.1] <= 0.0).all()
    assert ((fc != 0.0) & (abs(s) < 0.1)).sum() == 0  # no force off the stops
    assert int(ds.n_impacts) >= 1
    # each impact returns less energy: the slider's speed after the first is below 1
    assert abs(ds.slider_velocity.values[-1]) < 0.99


def _rail_fixed(n, seed):
    """Fixed rows with every rail term mixed over the lanes: off, small, large."""
    rng = np.random.default_rng(seed)

    def some(values):
        return rng.choice(values, n)

    return dict(
        FIXED,
        F_r=some([0.0, 0.05, 2.0]),
        c_r=some([0.0, 0.5]),
        k_r=some([0.0, 50.0]),
        c_s=some([0.0, 1.0, 50.0]),
    )


@pytest.mark.parametrize("lyapunov", [0, 2])
def test_rail_bitwise_single_run_equals_batched(lyapunov):
    points = mixed_points(13, seed=11)
    fixed = _rail_fixed(13, seed=12)
    batched = run(run_chunk_batched, points, fixed=fixed, lyapunov=lyapunov)
    assert_same(batched, run(reduce.run_chunk, points, fixed=fixed, lyapunov=lyapunov))


@pytest.mark.parametrize("lyapunov", [0, 2])
@pytest.mark.parametrize("term", params.RAIL)
def test_each_rail_term_alone_bitwise_single_run_equals_batched(term, lyapunov):
    # blocks where no lane has the other terms: the batched step leaves their work out
    # (lane_contacts.lane_contact), and must still give the single-run kernel's results
    points = mixed_points(9, seed=13)
    rng = np.random.default_rng(14)
    value = {"F_r": 2.0, "c_r": 0.5, "k_r": 50.0, "c_s": 1.0}[term]
    fixed = dict(FIXED, **{term: rng.choice([0.0, value], 9)})
    batched = run(run_chunk_batched, points, fixed=fixed, lyapunov=lyapunov)
    assert_same(batched, run(reduce.run_chunk, points, fixed=fixed, lyapunov=lyapunov))


def test_rail_needs_the_monolithic_scheme(warm_simulate):
    with pytest.raises(ValueError, match=r"F_r = 0\.5 needs scheme = 'monolithic'"):
        warm_simulate(F_r=0.5, scheme="staggered", T=0.01)
    with pytest.raises(ValueError, match="c_s must be >= 0, got -1"):
        warm_simulate(c_s=-1.0, T=0.01)
    assert params.RAIL == ("F_r", "c_r", "k_r", "c_s")


def test_orbit_multipliers_of_the_rail_slider():
    """Stops out of reach: the slider's own multipliers over a period T are analytic, the
    damped oscillator's exp((−c_r/2m ± iω_d)T), the damper's exp(−c_r T/m) beside the one
    multiplier 1 of any rest position, and friction's 1 (stuck anywhere) beside 0."""
    import sweep

    m, k_r, c_r, omega = 2.0, 200.0, 0.4, 30.0
    base = dict(omega=omega, E=0.05, m=m, kappa=1e4, d=0.01, g1=5.0, g2=5.0)
    T = 2 * math.pi / omega
    zeta = c_r / (2 * m)
    w_d = math.sqrt(k_r / m - zeta**2)
    ds = sweep.find_orbit(dict(base, k_r=k_r, c_r=c_r))
    assert int(ds.orbit_status) == 0 and int(ds.neutral_multipliers) == 0
    assert float(ds.floquet_modulus[0]) == pytest.approx(math.exp(-zeta * T), rel=1e-7)
    angle = (w_d * T + math.pi) % (2 * math.pi) - math.pi
    assert abs(float(ds.floquet_argument[0])) == pytest.approx(abs(angle), rel=1e-6)
    ds = sweep.find_orbit(dict(base, c_r=c_r))
    assert int(ds.neutral_multipliers) == 1 and float(ds.floquet_modulus[0]) == 1.0
    assert float(ds.floquet_modulus[1]) == pytest.approx(math.exp(-c_r * T / m), rel=1e-7)
    ds = sweep.find_orbit(dict(base, F_r=0.01))
    assert int(ds.neutral_multipliers) == 1 and float(ds.floquet_modulus[0]) == 1.0
    assert float(ds.floquet_modulus[-1]) == 0.0


def test_sweep_continuation_refine_and_branch_with_the_rail(tmp_path):
    """The rail's terms as a sweep axis through continuation, Lyapunov, Floquet and refine,
    and as a branch's parameter: every point computed, the friction's effect where impacts
    move the slider, the branch converged all the way."""
    import sweep

    grid = {"omega": [80.0, 100.0, 120.0], "m": [1.0], "kappa": [1e5], "d": [0.01]}
    numerics = {"dt": 1e-4, "transient_periods": 20, "record_periods": 20, "lyapunov_count": 1}
    ds = sweep.run(
        {**grid, "F_r": [0.0, 5.0]}, {"E": 0.2}, {**numerics, "refine": True, "floquet": True},
        store=tmp_path / "rail.nc", continuation={"axis": "omega", "direction": "both"},
        progress=False,
    )  # fmt: skip
    assert (ds.status.values == 0).all()
    amp = ds.tip_amplitude
    assert np.isfinite(amp.values).all()
    drift = abs(ds.slider_drift.sel(F_r=5.0).values).max()
    assert drift <= abs(ds.slider_drift.sel(F_r=0.0).values).max()
    branch = sweep.continue_orbit(
        {"omega": 120.0, "E": 0.2, "m": 1.0, "kappa": 1e5, "d": 0.01}, "c_s", 2.0
    )
    assert (branch.status.values == 0).all() and float(branch.c_s.max()) == pytest.approx(2.0)
    assert (branch.newton_residual.values < 1e-8).all()
    # the branch's end is the orbit Newton finds from a settled run at c_s = 2 on its own
    alone = sweep.find_orbit(
        {"omega": 120.0, "E": 0.2, "m": 1.0, "kappa": 1e5, "d": 0.01, "c_s": 2.0}
    )
    assert float(branch.tip_amplitude[-1]) == pytest.approx(float(alone.tip_amplitude), rel=1e-8)
    assert float(branch.tip_amplitude[-1]) != float(branch.tip_amplitude[0])


def test_sweep_stick_fraction_is_the_share_of_the_located_stick_phases(warm_simulate, tmp_path):
    """The sweep's ``stick_fraction`` (the kernel's count of steps that end stuck) against
    the share of its window the stick phases of ``simulate`` hold (their onsets located
    inside the step, numerics §14): the two differ by at most a step per phase. A slider
    held between its impacts (F_r 50 against four impacts a period), and 0 without friction."""
    import sweep

    omega, F_r, R = 30.0, 50.0, 6
    numerics = {"dt": 1e-4, "transient_periods": 4, "record_periods": R, "M": 25}
    grid = {"omega": [omega], "m": [1.0], "kappa": [1e5], "d": [0.01], "F_r": [0.0, F_r]}
    ds = sweep.run(grid, {}, numerics, store=tmp_path / "stick.nc", progress=False).load()
    assert float(ds.stick_fraction.sel(F_r=0.0).squeeze()) == 0.0
    point = ds.sel(F_r=F_r).squeeze()
    dt = float(point.time_step)
    t0 = int(point.transient_periods_used) * 2 * math.pi / omega
    t1 = t0 + R * 2 * math.pi / omega
    run = warm_simulate(omega=omega, m=1.0, kappa=1e5, d=0.01, F_r=F_r, T=t1, dt=dt, M=25)
    start, duration = run.stick_time.values, run.stick_duration.values
    end = np.where(np.isnan(duration), t1, start + duration)
    inside = np.clip(np.minimum(end, t1) - np.maximum(start, t0), 0.0, None)
    share = inside.sum() / (t1 - t0)
    phases = int((inside > 0).sum())
    assert phases >= 10 and share > 0.03
    held = float(point.stick_fraction)
    assert abs(held - share) <= (phases + 1) * dt / (t1 - t0)
    assert point.stick_fraction.attrs["units"] == "1"


def test_a_file_from_before_the_rail_reads_as_the_paper_model():
    """A branch file written before the rail's terms existed has none of them in its
    attributes: they were 0. A file missing another model parameter is refused by name."""
    attrs = {n: float(i + 1) for i, n in enumerate(params.MODEL_NAMES) if n not in params.RAIL}
    model = params.model_of_attrs(attrs)
    assert [model[n] for n in params.RAIL] == [0.0] * 4 and model["omega"] == attrs["omega"]
    with pytest.raises(ValueError, match=r"no model parameter\(s\) \['kappa'\]"):
        params.model_of_attrs({n: v for n, v in attrs.items() if n != "kappa"})
