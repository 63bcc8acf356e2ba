"""Lyapunov exponents from the exact derivative of the HHT step (numerics §9), checked against
the linear system's eigenvalues, the free slider's zero exponents, and two-trajectory
(Benettin) estimates from the kernel's own step."""

import math

import numpy as np
import pytest

import sweep
from kernels.containers import COLUMN, Model, Numerics, Record
from kernels.point import single_run
from kernels.step.constants import prepare
from kernels.step.record import new_stats, no_events
from kernels.step.tangent import new_tangents, no_tangents, reference_frequency
from tests.conftest import semi_discrete_matrix

M = 25


def test_linear_case_matches_the_eigenvalues(warm_simulate):
    """Gaps of 0: the stop is a spring κ(u₀ − x) at all times and the system is linear; its
    exponents are the real parts of the semi-discrete matrix's eigenvalues."""
    a2, d, kappa, m = 300.0, 0.002, 1e4, 1.0
    real = np.sort(np.linalg.eigvals(semi_discrete_matrix(a2, d, kappa, m)).real)[::-1]
    np.testing.assert_allclose(real[:4], [-0.6470, -0.6470, -14.996, -14.996], rtol=1e-3)
    ds = sweep.simulate(
        omega=30.0, E=0.0, m=m, kappa=kappa, d=d, g1=0.0, g2=0.0, v0=1.0, T=200.0, dt=1e-4,
        output_dt=1.0, energy=False, lyapunov_count=4,
    )  # fmt: skip
    np.testing.assert_allclose(ds.lyapunov.values, real[:4], rtol=0.05)  # 2.8 % at worst here
    assert ds.lyapunov.attrs["units"] == "1"  # per unit of nondimensional time (CF)
    running = ds.lyapunov_running
    assert running.dims == ("lyapunov_time", "exponent") and running.sizes["exponent"] == 4
    assert float(running.lyapunov_time[-1]) == pytest.approx(200.0, rel=1e-3)
    np.testing.assert_array_equal(running.values[-1], ds.lyapunov.values)
    # the estimate converges: its error shrinks from the first tenth of the run to the end
    first = abs(running.values[len(running) // 10, 2] - real[2])
    assert abs(ds.lyapunov.values[2] - real[2]) < first


def test_free_slider_gives_two_zero_exponents(warm_simulate):
    """No contact (gaps far wider than the motion): the slider drifts freely, its x, ẋ give
    exponents → 0, the damped beam's are negative."""
    ds = sweep.simulate(
        omega=30.0, E=0.01, m=1.0, kappa=1e4, d=0.01, g1=1.0, g2=1.0, xdot0=0.01, T=50.0,
        dt=1e-4, output_dt=1.0, energy=False, lyapunov_count=3,
    )  # fmt: skip
    assert int(ds.n_impacts) == 0
    lam = ds.lyapunov.values
    assert abs(lam[0]) < 0.1 and abs(lam[1]) < 0.1
    assert lam[2] < -10.0  # the first beam mode: −d·ω₁²/2 = −18.5


def benettin(case: dict, dt: float, periods: int, delta: float = 1e-9) -> float:
    """The largest exponent from two trajectories of the kernel's own step (single_run.advance),
    the second δ away along the tangent code's first starting vector, pulled back to δ
    every drive period, in the tangent code's norm (u, v/ω_ref, x, ẋ/ω_ref): the same
    quantity as the tangent estimate, by finite differences."""
    model = Model(**case, g1=0.1, g2=0.1, x0=0.0, xdot0=0.0, a2=300.0)
    numerics = Numerics(M, dt, -0.01, 0, 0)
    k, factors, base = prepare(model, numerics)
    _, _, other = prepare(model, numerics)
    steps = round(2 * math.pi / case["omega"] / dt)
    c = 1.0 / reference_frequency(case.get("a2", 300.0))
    record = Record(steps, np.empty((0, len(COLUMN))), np.empty((0, M + 1)), False, *no_events())
    none = no_tangents(M)

    def difference(a, b):
        return (b.u - a.u, b.v - a.v, b.a - a.a, b.x - a.x, b.xd - a.xd, b.xa - a.xa, b.fc - a.fc)

    def norm(dz):
        return math.sqrt(
            np.sum(dz[0] ** 2) + c * c * np.sum(dz[1] ** 2) + dz[3] ** 2 + (c * dz[4]) ** 2
        )

    start = new_tangents(1, M, steps, 0, 300.0)  # unit length in the norm
    other.u[:] += delta * start.beam[0, 0]
    other.v[:] += delta * start.beam[0, 1]
    other.a[:] += delta * start.beam[0, 2]
    sl = delta * start.slider[0]
    other = other._replace(x=other.x + sl[0], xd=other.xd + sl[1], xa=other.xa + sl[2], fc=sl[3])
    total = 0.0
    for _ in range(periods):
        base, _, code1 = single_run.advance(k, factors, base, steps, record, new_stats(), none)
        other, _, code2 = single_run.advance(k, factors, other, steps, record, new_stats(), none)
        assert code1 == code2 == 0
        dz = difference(base, other)
        size = norm(dz)
        total += math.log(size / delta)
        scale = delta / size
        other.u[:] = base.u + scale * dz[0]
        other.v[:] = base.v + scale * dz[1]
        other.a[:] = base.a + scale * dz[2]
        other = other._replace(
            x=base.x + scale * dz[3],
            xd=base.xd + scale * dz[4],
            xa=base.xa + scale * dz[5],
            fc=base.fc + scale * dz[6],
        )
    return total / (periods * steps * dt)


@pytest.mark.parametrize(
    "name,case,sign",
    [
        # the paper's Figure 3 (lighter slider, elastic beam), stops at κ = 1e5: chaos
        ("figure 3", dict(omega=10.0, E=0.2, m=1.0, kappa=1e5, d=0.0), 1),
        # its Figure 7 (the same, viscous): a periodic orbit
        ("figure 7", dict(omega=10.0, E=0.2, m=1.0, kappa=1e5, d=0.01), -1),
    ],
)
def test_tangent_exponent_agrees_with_two_trajectories(warm_simulate, name, case, sign):
    period = 2 * math.pi / case["omega"]
    dt = period / round(period / 2e-5)
    periods = 32
    ds = sweep.simulate(
        **case, T=periods * period, dt=dt, output_dt=period, energy=False, lyapunov_count=1
    )
    tangent = float(ds.lyapunov[0])
    two_trajectories = benettin(case, dt, periods)
    assert np.sign(tangent) == np.sign(two_trajectories) == sign, (tangent, two_trajectories)
    assert tangent == pytest.approx(two_trajectories, rel=5e-3)  # 5e-4 and 8e-5 here


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"lyapunov_count": 80}, r"lyapunov_count must be an integer from 0 \(off\) to the "
         r"state's dimension 3M \+ 4 = 79, got 80"),
        ({"lyapunov_count": -1}, r"lyapunov_count must be an integer .* got -1"),
        ({"lyapunov_count": True}, r"lyapunov_count must be an integer .* got True"),
        ({"lyapunov_count": 1, "scheme": "staggered"},
         r"lyapunov_count > 0 needs scheme = 'monolithic'"),
    ],
)  # fmt: skip
def test_bad_lyapunov_count_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        sweep.simulate(T=1e-3, dt=1e-4, output_dt=1e-4, **kwargs)


def test_zero_gaps_are_allowed_and_negative_ones_refused(warm_simulate):
    ds = sweep.simulate(g1=0.0, g2=0.0, T=0.01, dt=1e-4, output_dt=1e-3)
    assert ds.attrs["status"] == 0 and float(ds.contact_fraction) > 0.9  # a spring, always on
    with pytest.raises(ValueError, match=r"g2 must be >= 0 \(0: a stop touching the tip"):
        sweep.simulate(g2=-0.01)


def test_sweep_exponents_are_the_window_of_a_plain_run(tmp_path, warm_simulate):
    """The sweep's exponent of a point is the growth its tangent vector has over the
    recorded window; simulate's running estimate of the same run gives it back."""
    grid = {"omega": [10.0], "d": [0.0, 0.01]}
    fixed = {"E": 0.2, "m": 1.0, "kappa": 1e5}
    numerics = {
        "dt": 2e-5,
        "transient_periods": 8,
        "record_periods": 24,
        "max_transient_periods": 8,
    }
    ds = sweep.run(grid, fixed, numerics, store=tmp_path / "l.nc", progress=False)
    assert ds.lyapunov.dims == ("omega", "m", "kappa", "d", "exponent")
    lam = ds.lyapunov.squeeze(("omega", "m", "kappa")).values[:, 0]
    assert lam[0] > 5.0 and lam[1] < 0.0  # figure 3's chaos, figure 7's periodic orbit
    for j, d in enumerate((0.0, 0.01)):
        dt = float(ds.time_step.squeeze(("omega", "m", "kappa"))[j])
        period = 2 * math.pi / 10.0
        steps = round(period / dt)
        run = sweep.simulate(
            omega=10.0, **fixed, d=d, T=32 * steps * dt, dt=dt, output_dt=steps * dt,
            energy=False, lyapunov_count=1,
        )  # fmt: skip
        sums = run.lyapunov_running.values[:, 0] * run.lyapunov_time.values  # log growth
        window = (sums[31] - sums[7]) / (24 * steps * dt)
        assert lam[j] == pytest.approx(window, rel=1e-9)


def test_floquet_multiplier_of_the_linear_case(tmp_path):
    """Gaps of 0 (linear): the forced response is a period-1 orbit whose leading multiplier
    is exp(λ₁·2π/ω), λ₁ the leading real part of the semi-discrete matrix."""
    from sweep.figures import maps as maps_plot

    fixed = {"E": 0.02, "g1": 0.0, "g2": 0.0, "d": 0.002, "kappa": 1e4, "m": 1.0}
    ds = sweep.run({"omega": [30.0, 45.0]}, fixed, {"floquet": True}, store=tmp_path / "f.nc")
    real = np.sort(np.linalg.eigvals(semi_discrete_matrix(300.0, 0.002, 1e4, 1.0)).real)[::-1]
    expected = np.exp(real[0] * 2 * np.pi / np.array([30.0, 45.0]))  # 0.87327, 0.91362
    assert list(ds.period.values.ravel()) == [1, 1]
    np.testing.assert_allclose(ds.floquet_modulus.values.ravel(), expected, rtol=1e-3)
    assert ds.floquet_argument.attrs["units"] == "rad"
    fig = maps_plot.floquet_map(ds)
    assert fig.axes[0].get_xlabel() == "ω [1]"


def test_refine_tells_behaviour_from_numerical_noise(tmp_path):
    """At Δt_p/2 and Δt_p/4 the periodic figure-7 point moves by 1e-7; the chaotic figure-3
    point changes its amplitude, as chaos does, but its exponent moves by less than the
    exponent's own error: neither is flagged (the rules that flag: tests/test_verdict.py)."""
    grid = {"omega": [10.0], "d": [0.0, 0.01]}
    numerics = {
        "refine": True, "refine_levels": 2, "dt": 2e-5, "transient_periods": 8,
        "record_periods": 24, "max_transient_periods": 8,
    }  # fmt: skip
    ds = sweep.run(grid, {"E": 0.2, "m": 1.0, "kappa": 1e5}, numerics, store=tmp_path / "r.nc")
    ds = ds.squeeze(("omega", "m", "kappa"))
    assert list(ds.refinement.values) == [2, 4]
    assert list(ds.dt_sensitive.values) == [0, 0]
    amp, fine = ds.tip_amplitude.values, ds.refined_tip_amplitude.values
    assert (abs(fine[1] / amp[1] - 1) < 1e-5).all()
    assert (abs(fine[0] / amp[0] - 1) > 1e-3).all()
    lam = ds.lyapunov.values[:, 0]
    moved = np.abs(ds.refined_lyapunov.values - lam[:, None])
    assert lam[0] > 0 and (ds.refined_lyapunov.values[0] > 0).all()
    assert (moved[1] < 1e-2 * abs(lam[1])).all()


@pytest.mark.parametrize(
    "numerics,match",
    [
        ({"lyapunov_count": 80}, r"lyapunov_count must be an integer from 0 .* = 79, got 80"),
        ({"lyapunov_count": -2}, r"lyapunov_count must be an integer .* got -2"),
        ({"lyapunov_count": 1, "scheme": "staggered"}, r"needs scheme = 'monolithic'"),
        ({"refine_tol": 0.0}, r"refine_tol must be a number > 0, got 0.0"),
        ({"refine_tol": -1e-3}, r"refine_tol must be a number > 0, got -0.001"),
        ({"floquet": 1}, r"floquet must be true or false, got 1"),
        ({"refine": "yes"}, r"refine must be true or false, got 'yes'"),
        (
            {"floquet": True, "scheme": "staggered", "lyapunov_count": 0},
            r"floquet = true needs scheme = 'monolithic' .* got scheme = 'staggered'",
        ),
        ({"refine_levels": 0}, r"refine_levels must be an integer from 1 to 3 .* got 0"),
        ({"refine_levels": 2.0}, r"refine_levels must be an integer from 1 to 3 .* got 2.0"),
        ({"refine_levels": 4}, r"refine_levels must be an integer from 1 to 3 .* got 4"),
    ],
)
def test_bad_chaos_numerics_are_refused(tmp_path, numerics, match):
    with pytest.raises(ValueError, match=match):
        sweep.run({"omega": [30.0]}, numerics=numerics, store=tmp_path / "x.nc")
    assert not list(tmp_path.iterdir())


def test_more_exponents_than_a_block_has_lanes(tmp_path, warm_simulate):
    """k = 8 needs 9 lanes: such a sweep runs in the single-run kernel, the same numbers."""
    numerics = {"transient_periods": 2, "record_periods": 2, "samples_per_period": 16,
                "max_order": 4, "lyapunov_count": 8, "max_transient_periods": 2}  # fmt: skip
    ds = sweep.run({"omega": [30.0]}, {"d": 0.01}, numerics, store=tmp_path / "k.nc")
    lam = ds.lyapunov.values.ravel()
    assert lam.shape == (8,) and np.isfinite(lam).all()
    short = sweep.simulate(omega=30.0, d=0.01, T=0.1, dt=1e-4, output_dt=1e-2, lyapunov_count=8)
    assert short.sizes["lyapunov_time"] == 0 and np.isnan(short.lyapunov.values).all()
