"""The batched lockstep kernel gives, bit for bit, what the single-run kernel gives."""

import numpy as np
import pytest

from kernels import cancel, reduce, status, window
from kernels.batch import run_chunk_batched
from kernels.containers import ChunkConfig

FIXED = dict(E=0.2, g1=0.1, g2=0.1, x0=0.0, xdot0=0.0, a2=300.0)
S = 32


def run(fn, points, scheme=0, forcing=0, transient=2, record=4, fixed=FIXED, dt=1e-4):
    out = window.chunk_outputs(len(points), record, S)
    config = ChunkConfig(
        **fixed,
        M=25,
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
    )
    assert fn(np.ascontiguousarray(points), config, out, cancel.new_flag()) == 0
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
