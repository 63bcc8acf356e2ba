"""The kernels against what a user would otherwise run (issue: benchmarks 1–3).

``python -m pytest benchmarks --benchmark-enable`` prints the figures and their ratios;
in the normal test run each executes once, untimed, and checks that the baselines compute
the same thing as the kernels.
"""

import math

import numpy as np
import pytest

import kernels
import sweep
from benchmarks.baselines import CASE, numpy_hht, radau
from benchmarks.conftest import record
from kernels import cancel
from kernels.containers import Lines
from kernels.lanes.pool import run_chunk_batched
from kernels.point import chunk as reduce
from sweep.engine.compute import chunk_config, no_starts, warm_kernels
from sweep.spec.defaults import DEFAULT_FIXED, DEFAULT_GRID, DEFAULT_NUMERICS
from sweep.spec.grid import make_spec

# The baselines take the same Δt = 1e-4 steps at κ = 1e5 (Δt·√(κ(2/h + 1/m)) = 0.26) to
# time the same work, and the equal-accuracy test measures its error directly: the
# under-resolution warning says nothing there.
pytestmark = pytest.mark.filterwarnings("ignore:contact is under-resolved:RuntimeWarning")


def chunk_args(points, spec):
    nm = spec.numerics
    n = len(points)
    out = kernels.chunk_outputs(
        n, nm.record_periods, nm.samples_per_period, nm.M, nm.lyapunov_count
    )
    lines = Lines(np.arange(n + 1, dtype=np.int64), np.arange(n, dtype=np.int64))
    return points, chunk_config(spec), lines, no_starts(n, nm.M), out, cancel.new_flag()


def steps_run(points, spec, out) -> int:
    """Time steps the points took: each its transient as grown (steady state) and window."""
    nm = spec.numerics
    per_period = kernels.total_steps(
        points, nm.dt, nm.samples_per_period, nm.M, nm.max_contact_resolution, 1
    )
    return int((per_period * (out.transient_used + nm.record_periods)).sum())


@pytest.fixture(scope="module")
def sweep_points(benchmark_disabled):
    """The default grid's points in the sweep's chunks of 64 (ω fastest), and its spec, with
    the transient at its nominal length (max_transient_periods = transient_periods): the
    kernels' throughput on the work an ordinary sweep had before steady-state detection."""
    fixed_length = {
        "max_transient_periods": DEFAULT_NUMERICS["transient_periods"],
        "lyapunov_count": 0,  # the kernels alone (their tangent lanes: test_lyapunov_cost)
    }
    spec = make_spec(DEFAULT_GRID, DEFAULT_FIXED, {**DEFAULT_NUMERICS, **fixed_length})
    pts = spec.points(0, spec.n_points)
    if benchmark_disabled:
        pts = pts[:: len(pts) // 16]
        quick = dict(
            transient_periods=1,
            record_periods=2,
            period_max=1,
            max_transient_periods=1,
            lyapunov_count=0,
        )
        spec = make_spec(DEFAULT_GRID, DEFAULT_FIXED, {**DEFAULT_NUMERICS, **quick})
    warm_kernels()
    return np.ascontiguousarray(pts), spec


@pytest.fixture(scope="module")
def benchmark_disabled(request):
    config = request.config
    return config.getoption("benchmark_disable") and not config.getoption("benchmark_enable")


def time_chunks(benchmark, fn, points, spec, name):
    """Run ``fn`` over the points in the sweep's chunks of 64, once untimed (it also checks
    the work), then timed; record point-steps/s under ``name``. Returns the chunks' args."""
    chunks = [
        chunk_args(np.ascontiguousarray(points[i : i + 64]), spec)
        for i in range(0, len(points), 64)
    ]

    def all_chunks():
        for args in chunks:
            fn(*args)

    all_chunks()
    steps = sum(steps_run(args[0], spec, args[4]) for args in chunks)
    nm = spec.numerics
    assert steps == kernels.total_steps(
        points, nm.dt, nm.samples_per_period, nm.M, nm.max_contact_resolution,
        nm.transient_periods + nm.record_periods,
    ).sum()  # fmt: skip
    benchmark.pedantic(all_chunks, rounds=2, iterations=1)
    record(benchmark, f"{name}, default grid (point-steps/s)", steps, "point-steps/s")
    return chunks


@pytest.mark.parametrize("kernel", ["single-run", "batched"])
def test_chunk_kernels(benchmark, sweep_points, kernel):
    """The raw kernels over the default grid, one core, chunk by chunk as a sweep runs."""
    points, spec = sweep_points
    fn = reduce.run_chunk if kernel == "single-run" else run_chunk_batched
    chunks = time_chunks(benchmark, fn, points, spec, f"{kernel} kernel")
    assert all(np.isfinite(args[4].tip_amplitude).all() for args in chunks)


def test_lyapunov_cost(benchmark, sweep_points):
    """The batched kernel over the default grid with one Lyapunov exponent (a tangent lane
    beside each point's own): its cost against the same points without (the bound:
    2.2 ×)."""
    points, spec = sweep_points
    with_tangent = make_spec(
        DEFAULT_GRID, DEFAULT_FIXED, {**spec.numerics.as_dict(), "lyapunov_count": 1}
    )
    name = "batched kernel + 1 Lyapunov exponent"
    chunks = time_chunks(benchmark, run_chunk_batched, points, with_tangent, name)
    assert all(np.isfinite(args[4].lyapunov).all() for args in chunks)


RAIL_ON = {"F_r": 0.05, "c_r": 0.05, "c_s": 1.0}  # friction, damper, damped stops (numerics §14)


@pytest.mark.parametrize("k", [0, 1])
def test_rail_cost(benchmark, sweep_points, benchmark_disabled, k):
    """The batched kernel over the default grid with the rail's friction, damper and damped
    stops on at every point (``RAIL_ON``), k Lyapunov exponents: against the same grid
    without them (the bound: 0.85 × the speed before the rail; its terms at 0 run the
    step's version without them, the grid's figures above)."""
    points, spec = sweep_points
    numerics = {**spec.numerics.as_dict(), "lyapunov_count": k}
    rail = make_spec(DEFAULT_GRID, {**DEFAULT_FIXED, **RAIL_ON}, numerics)
    pts = rail.points(0, rail.n_points)
    if benchmark_disabled:
        pts = pts[:: len(pts) // 16]  # as sweep_points
    assert len(pts) == len(points)
    name = f"rail on, batched kernel, k = {k}"
    chunks = time_chunks(benchmark, run_chunk_batched, np.ascontiguousarray(pts), rail, name)
    assert all(np.isfinite(args[4].tip_amplitude).all() for args in chunks)


def test_numpy_solve_banded_loop(benchmark, benchmark_disabled):
    n = 300 if benchmark_disabled else 3000
    tips = benchmark.pedantic(numpy_hht, args=(n, 1e-4), rounds=3, iterations=1)
    record(benchmark, "NumPy + solve_banded HHT loop (steps/s)", n, "steps/s")
    # the same step as the kernel, to rounding
    ds = sweep.simulate(**CASE, T=n * 1e-4, dt=1e-4, output_dt=1e-4, energy=False)
    np.testing.assert_allclose(ds.tip.values[1:], tips, rtol=0, atol=1e-10 * abs(tips).max())


def test_radau_against_kernel_at_equal_accuracy(benchmark, benchmark_disabled):
    T = 0.02 if benchmark_disabled else 0.1  # the first impact is at t ≈ 0.052
    reference = sweep.simulate(**CASE, T=T, dt=1e-6, output_dt=T, energy=False).tip.values[-1]
    tip, _ = benchmark.pedantic(
        radau, args=(T,), kwargs=dict(rtol=1e-4, atol=1e-6), rounds=1, iterations=1
    )
    record(
        benchmark, "solve_ivp Radau (analytic Jacobian) (simulated time/s)", T, "simulated time/s"
    )
    err_radau = abs(tip - reference)
    coarse = sweep.simulate(**CASE, T=T, dt=1e-4, output_dt=T, energy=False).tip.values[-1]
    err_kernel = abs(coarse - reference)
    assert err_radau < 1e-5 and err_kernel < 1e-4
    # second order: the Δt that gives Radau's error
    dt = 1e-4 * math.sqrt(err_radau / err_kernel)
    steps = math.ceil(T / dt)
    equal = sweep.simulate(**CASE, T=T, dt=T / steps, output_dt=T, energy=False)
    assert abs(equal.tip.values[-1] - reference) < 3 * err_radau
    RESULTS_DT["dt"] = T / steps


RESULTS_DT: dict = {}


def test_kernel_at_equal_accuracy(benchmark, benchmark_disabled):
    dt = RESULTS_DT.get("dt", 2e-5)
    T = 1.0 if not benchmark_disabled else 0.01
    steps = round(T / dt)
    kw = dict(CASE, T=steps * dt, dt=dt, output_dt=steps * dt, energy=False)
    sweep.simulate(**kw)
    benchmark.pedantic(sweep.simulate, kwargs=kw, rounds=3, iterations=1)
    record(
        benchmark,
        f"kernel at equal accuracy (dt = {dt:.2e}) (simulated time/s)",
        steps * dt,
        "simulated time/s",
    )
