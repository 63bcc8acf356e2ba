"""The orbit's map (numerics §13): continuous where an event's crossing moves across a step
end, its tangent the map's own derivative, Newton quadratic on it, the validated multipliers
kept, and branches that stay where the model is defined."""

import logging
import math

import numpy as np
import pytest

import sweep
from kernels import PARAM, Numerics
from sweep import params
from sweep.orbits import continuation, orbit
from sweep.orbits.orbit import setting
from sweep.periodic import Problem, correct, period_map
from sweep.periodic.floquet import fixed_point
from sweep.variables import ORBIT_STATE

# numerics §11's trust case B: the RK4 of the ODE (Δt 1e-6, Newton on its map) gives |μ| 0.48726
CASE_B = {"omega": 75.0, "E": 0.05, "m": 0.1, "kappa": 1e5, "d": 0.001}
STEPS = 2304  # the orbit's step count at the sweep's default numerics


def problem_at(values, steps, period=1):
    row = np.array([{**params.MODEL_DEFAULTS, **values}[n] for n in PARAM._fields], dtype=float)
    dt = 2 * math.pi / row[PARAM.omega] / steps
    return Problem(row, None, Numerics(25, dt, -0.01, 0, 0), steps, period)


@pytest.fixture(scope="module")
def orbit_b():
    """Case B's orbit from its settled run, and Newton's record of getting there."""
    return sweep.find_orbit(CASE_B)


@pytest.fixture(scope="module")
def fixed_b(orbit_b):
    p = problem_at(CASE_B, STEPS)
    z = np.concatenate([np.ravel(orbit_b[name].values) for name in ORBIT_STATE])
    return p, correct(p, z)


def test_newton_converges_quadratically_from_a_settled_start(orbit_b):
    assert int(orbit_b.orbit_status) == 0
    assert int(orbit_b.newton_iterations) <= 4
    assert float(orbit_b.newton_residual) <= 1e-10
    assert int(orbit_b.attrs["steps_per_period"]) == STEPS
    assert orbit_b.attrs["alpha"] == 0.0  # the trapezoidal member (numerics §13)
    assert orbit_b.attrs["newton_start"] == "the settled run's final state (period 1)"


def test_the_trust_cases_multipliers_hold(orbit_b):
    lead = float(orbit_b.floquet_modulus[int(orbit_b.neutral_multipliers)])
    assert abs(lead / 0.48726 - 1) < 5e-3  # the RK4 of numerics §11
    a = sweep.find_orbit({**CASE_B, "omega": 30.0, "kappa": 1e4})
    lead = float(a.floquet_modulus[int(a.neutral_multipliers)])
    assert int(a.orbit_status) == 0 and abs(lead / 0.6997 - 1) < 5e-3


def test_the_tangent_is_the_maps_own_derivative(fixed_b):
    """DΦ against central differences of Φ itself, column by column (numerics §13): the
    flow's tangent of §11 misses the map's by O(1) in the acceleration rows."""
    p, sol = fixed_b
    phi = p.phi()
    J = sol.evaluation.jacobian
    W = p.weights
    M = 25
    columns = [0, 7, M, M + 9, 2 * M, 2 * M + 3, 3 * M, 3 * M + 1, 3 * M + 2, 3 * M + 3]
    scale = np.abs(W[:, None] * J / W[None, :]).max()
    for delta in (1e-5, 1e-6):
        worst = 0.0
        for j in columns:
            e = np.zeros(J.shape[0])
            e[j] = delta / W[j]
            diff = (phi(sol.z + e, False).end - phi(sol.z - e, False).end) / (2 * e[j])
            worst = max(worst, float(np.abs(W * (diff - J[:, j]) / W[j]).max()))
        assert worst < 1e-5 * scale, (delta, worst / scale)


def _residual(p, z):
    end = p.phi()(z, jacobian_too=False).end
    return p.weights * (end - z)


def test_the_map_is_continuous_where_a_crossing_moves_across_a_step(fixed_b):
    """Along a line in the state (the slider moved), the residual's largest kink, bisected to
    a width of 1e-15: the two sides agree to rounding (with HHT-α whole steps and
    trapezoidal parts they differed by 1.5e-5 there)."""
    p, sol = fixed_b
    d = np.zeros(sol.z.size)
    d[3 * 25] = 1.0
    s = np.linspace(0.0, 1e-3, 201)
    R = np.array([_residual(p, sol.z + si * d) for si in s])
    D = np.diff(R, axis=0)
    spikes = np.abs(D[1:-1] - 0.5 * (D[:-2] + D[2:])).max(axis=1)
    j = int(np.argmax(spikes))
    a, b = s[j], s[j + 3]
    fa, fb = _residual(p, sol.z + a * d), _residual(p, sol.z + b * d)
    for _ in range(60):
        c = 0.5 * (a + b)
        fc = _residual(p, sol.z + c * d)
        if np.abs(fc - fa).max() / (c - a) > np.abs(fb - fc).max() / (b - c):
            b, fb = c, fc
        else:
            a, fa = c, fc
        if b - a < 1e-15:
            break
    assert b - a < 1e-14
    assert np.abs(fb - fa).max() < 1e-10 * np.linalg.norm(p.weights * sol.z)


def test_stiff_viscous_modes_are_kept_below_the_physical_multipliers():
    # the trapezoidal rule keeps exp(−4T/(d ω_max² Δt²)) of the fastest viscous mode: the
    # step count grows with d so that it stays ≤ 1e-3
    few = setting({**CASE_B, "d": 0.001}, None).steps
    many = setting({**CASE_B, "d": 0.1}, None).steps
    assert few == STEPS and many > 2 * few
    T, fastest = 2 * math.pi / 75.0, 16 * 300.0 * 25.0**4
    assert math.exp(-4 * T / (0.1 * fastest * (T / many) ** 2)) <= 1e-3


def test_a_branch_never_leaves_the_model():
    # a free slider's orbit along m toward 1e300: the arclength's scale is at most 10·m₀, so
    # the branch climbs at that pace; before, its first step left every orbit and it came
    # back with m = −9.6e292 as converged and stable
    free = {"g1": 10.0, "g2": 10.0, "m": 1.0, "kappa": 1e4, "d": 0.01, "E": 0.05, "omega": 40.0}
    ds = sweep.continue_orbit(free, "m", 1e300, max_points=6)
    assert (ds.m.values > 0).all() and np.isfinite(ds.m.values).all()
    assert ds.attrs["termination"] == "stopped at max_points = 6"
    p = problem_at(free, 256)
    p.axis = "m"
    assert continuation.outside_model(p, -1.0) == "m must be > 0"
    assert continuation.outside_model(p, math.nan) == "m must be > 0"
    assert continuation.outside_model(p, 2.0) == ""


def test_an_orbit_whose_run_is_not_ok_is_never_stable():
    # soft stops: the tip goes deeper into a stop than its gap (status deep penetration)
    ds = sweep.find_orbit({"omega": 10.0, "E": 0.3, "m": 1.0, "kappa": 30.0, "d": 0.01})
    assert int(ds.status) == 3 and int(ds.orbit_status) == 0
    assert int(ds.stable) == 0


def test_the_first_orbit_call_says_it_compiles(monkeypatch, caplog):
    class Cold:
        signatures = []

        class _cache:  # noqa: N801 (Numba's own attribute names)
            class _cache_file:  # noqa: N801
                @staticmethod
                def _load_index():
                    raise FileNotFoundError

    import kernels

    class Shared:  # the sweep's kernel compiled the split step the orbit's kernel shares
        signatures = ["compiled"]

    monkeypatch.setattr(kernels, "advance", Cold, raising=False)
    monkeypatch.setattr(kernels, "split_step", Cold, raising=False)
    monkeypatch.setattr(period_map, "_ANNOUNCED", False)
    with caplog.at_level(logging.WARNING, logger="sweep"):
        period_map.announce_compile()
    assert "compiling the orbit kernel" in caplog.text and "2-core machine" in caplog.text
    assert period_map.ORBIT_COMPILE_EMPTY in caplog.text  # nothing of it in the cache
    caplog.clear()
    monkeypatch.setattr(kernels, "split_step", Shared, raising=False)
    monkeypatch.setattr(period_map, "_ANNOUNCED", False)
    with caplog.at_level(logging.WARNING, logger="sweep"):
        period_map.announce_compile()
    assert period_map.ORBIT_COMPILE in caplog.text and "minute" not in caplog.text
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="sweep"):
        period_map.announce_compile()  # said once a process
    assert caplog.text == ""
    monkeypatch.setattr(period_map, "_ANNOUNCED", False)
    Cold.signatures = ["loaded"]
    with caplog.at_level(logging.WARNING, logger="sweep"):
        period_map.announce_compile()
    assert caplog.text == ""


def test_the_settling_run_takes_the_sweep_kernel_already_compiled(monkeypatch):
    """After a sweep with exponents, the first orbit's settling run takes that version of
    the sweep's kernel (a tangent lane), not the one without, compiled for it alone: the
    same state and period bit for bit; with neither on disk, the one without, announced."""
    s = setting(CASE_B, None)
    monkeypatch.setattr(orbit, "on_disk", lambda tangents, rail: not tangents)
    assert orbit.settling_count(False) == 0
    plain = orbit.settled(s)
    monkeypatch.setattr(orbit, "on_disk", lambda tangents, rail: tangents)
    assert orbit.settling_count(False) == 1
    lane = orbit.settled(s)
    np.testing.assert_array_equal(plain[0], lane[0])
    assert plain[1] == lane[1] == 1
    warmed = []
    monkeypatch.setattr(orbit, "on_disk", lambda tangents, rail: False)
    monkeypatch.setattr(orbit, "warm_sweep_kernels", lambda *how: warmed.append(how))
    assert orbit.settling_count(True) == 0
    assert warmed == [(False, True, logging.WARNING)]


def test_a_jacobian_that_left_float64_is_no_step_and_no_traceback(monkeypatch):
    real = period_map.OrbitMap.__call__

    def broken(self, z, jacobian_too=True, every=0):
        ev = real(self, z, jacobian_too, every)
        if jacobian_too:
            J = ev.jacobian.copy()
            J[0, 0] = np.inf
            ev = ev._replace(jacobian=J)
        return ev

    far = {"g1": 10.0, "g2": 10.0, "m": 1.0, "kappa": 1e4, "d": 0.01, "E": 0.05, "omega": 40.0}
    monkeypatch.setattr(period_map.OrbitMap, "__call__", broken)
    z = np.zeros(3 * 25 + 4)
    p = problem_at(far, 256)
    sol = correct(p, z + 1e-3)
    assert not sol.converged and sol.iterations == 0 and sol.residual == math.inf
    # the sweep's Floquet on the same map: no orbit, rather than a hang in LAPACK
    assert fixed_point(p.row, p.phi().numerics, 256, 1, z + 1e-3) is None


def test_the_reduced_tangents_give_the_whole_jacobian(fixed_b):
    """DΦⁿ from 2M + 2 tangent vectors after the first step (``OrbitMap._reduced``: every
    tangent is consistent after a step) is the one the 3M + 4 unit vectors carry, to
    rounding; the state and the samples are the same run's, bit for bit. (Samples every
    second step carry all 3M + 4: the comparison, both with runs of whole steps.)"""
    p, sol = fixed_b
    for period in (1, 2):
        phi = p.with_period(period).phi()
        assert phi.consistent
        reduced = phi(sol.z, jacobian_too=True, every=1)
        whole = phi(sol.z, jacobian_too=True, every=2)
        scale = np.abs(whole.jacobian).max()
        assert np.abs(reduced.jacobian - whole.jacobian).max() <= 1e-11 * scale
        np.testing.assert_array_equal(reduced.end, whole.end)
        np.testing.assert_array_equal(reduced.samples[1::2], whole.samples)
        assert reduced.impacts == whole.impacts == 2 * period
    damped = problem_at({**CASE_B, "c_s": 1.0}, STEPS).phi()
    assert not damped.consistent  # a damped stop's force jumps at onset: every vector carried


def test_runs_of_whole_steps_give_the_step_by_step_jacobian(fixed_b):
    """A run of L whole steps on one side applied as A^L from A's binary powers
    (``kernels.step.tangent``), against every vector through every step (the map told its
    derivative is not constant, as for a damped stop): the same DΦⁿ to the powers' rounding,
    the same end state bit for bit, and the same with powers too short for the longest run
    (the top one repeated)."""
    p, sol = fixed_b
    for period in (1, 2):
        phi = p.with_period(period).phi()
        runs = phi(sol.z, jacobian_too=True, every=2)
        assert phi._powers.shape[:2] == (2, phi.n_steps.bit_length())
        phi.consistent = False
        steps = phi(sol.z, jacobian_too=True, every=2)
        scale = np.abs(steps.jacobian).max()
        assert np.abs(runs.jacobian - steps.jacobian).max() <= 1e-9 * scale
        np.testing.assert_array_equal(runs.end, steps.end)
        np.testing.assert_array_equal(runs.samples, steps.samples)
    one = p.phi()
    one.consistent = False
    reference = one(sol.z, jacobian_too=True, every=2).jacobian
    short = p.phi()
    short(sol.z, jacobian_too=True, every=2)  # builds its powers
    short._powers = np.ascontiguousarray(short._powers[:, :3])  # A, A², A⁴ (of 12)
    J = short(sol.z, jacobian_too=True, every=2).jacobian
    assert np.abs(J - reference).max() <= 1e-9 * np.abs(reference).max()


def test_a_point_that_never_settles_starts_newton_on_its_closest_return():
    """ω 31 (m 0.1, κ 1e4, d 0.001, E 0.05): the settled run is chaotic (no period after
    200 periods; its strobes jump by half the state from period to period), so Newton starts
    on the closest return of the continued run and finds the unstable period-1 orbit
    embedded in the motion. Checked against Newton on the RK4 map of the same ODE from
    that state (numerics §11, Δt 1.4e-6): it converges there, |μ| within 0.2 % (measured
    1.87144 against 1.87161, −0.009 %)."""
    from tests.reference import make_params, rk4_floquet, rk4_max_dt

    case = {"omega": 31.0, "E": 0.05, "m": 0.1, "kappa": 1e4, "d": 0.001}
    s = setting(case, None)
    z0, found = orbit.settled(s)
    assert found == 0
    starts, returns = orbit.close_returns(s, z0, range(1, 4))
    assert 1 in starts and returns[1][1] <= orbit.RETURN_MAX
    ds = sweep.find_orbit(case)
    assert int(ds.orbit_status) == 0 and int(ds.period) == 1
    assert ds.attrs["newton_start"].startswith("the closest return of the settled run")
    assert float(ds.newton_residual) <= 1e-10
    lead = float(ds.floquet_modulus[int(ds.neutral_multipliers)])
    assert lead > 1.0 and int(ds.stable) == 0
    state = np.concatenate(
        [ds.orbit_u.values, ds.orbit_v.values, [float(ds.orbit_x), float(ds.orbit_xdot)]]
    )
    params = make_params(**case)
    steps = math.ceil(2 * math.pi / 31.0 / (0.95 * rk4_max_dt(params)))
    ref = rk4_floquet(params, state, 1, steps, diagnostics=False)
    assert ref["converged"]
    assert ref["mu1_modulus"] == pytest.approx(lead, rel=2e-3)
