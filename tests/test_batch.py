"""The batched lockstep kernel gives, bit for bit, what the single-run kernel gives."""

import numpy as np
import pytest

from kernels import cancel, status
from kernels.containers import PARAM, ChunkConfig, Lines, Starts
from kernels.lanes.pool import run_chunk_batched
from kernels.point import chunk as reduce
from kernels.point import summaries as window

FIXED = dict(
    E=0.2,
    g1=0.1,
    g2=0.1,
    x0=0.0,
    xdot0=0.0,
    a2=300.0,
    u0=0.0,
    v0=0.0,
    F_r=0.0,
    c_r=0.0,
    k_r=0.0,
    c_s=0.0,
)
S = 32
M = 25


def rows(points, fixed):
    """(ω, m, κ, d) rows and the fixed parameters → full parameter rows (PARAM)."""
    out = np.empty((len(points), len(PARAM)))
    for name in PARAM._fields:
        i = PARAM._fields.index(name)
        if name in ("omega", "m", "kappa", "d"):
            out[:, i] = points[:, ("omega", "m", "kappa", "d").index(name)]
        else:
            out[:, i] = fixed[name]
    return out


def singles(n):
    return Lines(np.arange(n + 1, dtype=np.int64), np.arange(n, dtype=np.int64))


def no_starts(n):
    return Starts(np.full(n, -1, dtype=np.int64), np.empty((0, 3, M)), np.empty((0, 4)))


def run(
    fn,
    points,
    scheme=0,
    forcing=0,
    transient=2,
    record=4,
    fixed=FIXED,
    dt=1e-4,
    lines=None,
    starts=None,
    max_transient=None,
    steady_tol=1e-6,
    lyapunov=0,
):
    n = len(points)
    out = window.chunk_outputs(n, record, S, M, lyapunov)
    config = ChunkConfig(
        M=M,
        scheme=scheme,
        forcing=forcing,
        alpha=-0.01,
        dt=dt,
        transient_periods=transient,
        record_periods=record,
        samples_per_period=S,
        period_max=2,
        period_tol=1e-3,
        max_resolution=0.0,
        steady_tol=steady_tol,
        max_transient_periods=3 * transient if max_transient is None else max_transient,
        lyapunov_count=lyapunov,
        step_divisor=1,
    )
    lines = singles(n) if lines is None else lines
    starts = no_starts(n) if starts is None else starts
    full = np.ascontiguousarray(rows(points, fixed))
    assert fn(full, config, lines, starts, out, cancel.new_flag()) == 0
    return out


def mixed_points(n, seed=0):
    """Points that differ in every parameter, so lanes of a block share nothing."""
    rng = np.random.default_rng(seed)
    return np.stack(
        [
            rng.uniform(20.0, 120.0, n),
            10 ** rng.uniform(-1, 1, n),
            10 ** rng.uniform(4, 6, n),
            rng.choice([0.0, 0.001, 0.01], n),
        ],
        axis=1,
    )


def assert_same(a, b):
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("n", [1, 8, 13])
def test_bitwise_identical_to_single_run(n):
    points = mixed_points(n)
    assert_same(run(run_chunk_batched, points), run(reduce.run_chunk, points))


def test_paper_forcing_and_no_transient():
    points = mixed_points(9, seed=1)
    assert_same(
        run(run_chunk_batched, points, forcing=1, transient=0),
        run(reduce.run_chunk, points, forcing=1, transient=0),
    )


def test_staggered_with_an_unstable_lane():
    points = mixed_points(8, seed=2)
    points[3, 1], points[3, 2] = 1e-4, 1e6  # Δt ≥ 2√(m/κ): refused
    out = run(run_chunk_batched, points, scheme=1)
    assert out.codes[3] == status.STAGGERED_UNSTABLE
    assert (
        np.isnan(out.tip_amplitude[3]) and np.isfinite(out.tip_amplitude[np.arange(8) != 3]).all()
    )
    assert_same(out, run(reduce.run_chunk, points, scheme=1))


def test_non_finite_lane():
    points = mixed_points(8, seed=3)
    huge = dict(FIXED, E=1e300)  # the state overflows
    out = run(run_chunk_batched, points, fixed=huge)
    assert (out.codes == status.NONFINITE).any()
    assert_same(out, run(reduce.run_chunk, points, fixed=huge))


def test_lanes_are_independent():
    """A point's result does not depend on the points that share its block."""
    points = mixed_points(8, seed=4)
    alone = run(run_chunk_batched, points[:1])
    together = run(run_chunk_batched, points)
    for x, y in zip(alone, together, strict=True):
        np.testing.assert_array_equal(x[0], y[0])


@pytest.mark.parametrize("k", [1, 3])
def test_tangent_lanes_are_bitwise_the_single_run_tangents(k):
    """k tangent vectors per point on lanes of their own: the exponents, and every other
    output, bitwise those of the single-run kernel."""
    points = mixed_points(7, seed=5)
    batched = run(run_chunk_batched, points, lyapunov=k, transient=3, record=4)
    assert_same(batched, run(reduce.run_chunk, points, lyapunov=k, transient=3, record=4))
    assert batched.lyapunov.shape == (7, k) and np.isfinite(batched.lyapunov).all()
    # the tangents do not change the points' own results
    plain = run(run_chunk_batched, points, transient=3, record=4)
    np.testing.assert_array_equal(plain.tip_amplitude, batched.tip_amplitude)


def test_a_sweep_compiles_only_the_step_it_runs():
    """The batched kernel's two versions of the step (with tangent lanes, without) are a
    type, not a value inside one compiled function: a fresh process that warms the kernels
    for a sweep with exponents holds only the version with tangent lanes, and one without
    exponents only the other (the first run's compile time)."""
    import subprocess
    import sys

    probe = (
        "import sys; from sweep.engine.compute import warm_kernels; "
        " from kernels.lanes.pool import run_pool;"
        " warm_kernels(int(sys.argv[1]));"
        " print([(str(s[-2]), str(s[-1])) for s in run_pool.signatures])"
    )
    for k, mode in ((1, "bool"), (0, "none")):  # and no rail terms: the version without
        out = subprocess.run(
            [sys.executable, "-c", probe, str(k)], capture_output=True, text=True, timeout=900
        )
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip() == str([(mode, "none")])
