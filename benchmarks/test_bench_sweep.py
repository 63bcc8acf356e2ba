"""The end-to-end default sweep (dask, reductions, storage) on 1 and 2 workers."""

import numpy as np
import pytest
import xarray as xr

import sweep
from benchmarks.conftest import record
from sweep.engine.compute import warm_kernels
from sweep.engine.scheduler import local_client
from sweep.spec.defaults import DEFAULT_CHUNK_SIZE, DEFAULT_FIXED, DEFAULT_GRID, DEFAULT_NUMERICS
from sweep.spec.grid import make_spec


@pytest.mark.parametrize("workers", [1, 2])
def test_default_sweep(benchmark, tmp_path, workers):
    grid, numerics = DEFAULT_GRID, DEFAULT_NUMERICS
    if benchmark.disabled:  # a quick pass through the same code
        grid = dict(DEFAULT_GRID, omega=[60.0, 90.0, 120.0])
        numerics = dict(DEFAULT_NUMERICS, transient_periods=1, record_periods=2)
    spec = make_spec(grid, DEFAULT_FIXED, numerics)
    nm = spec.numerics
    warm_kernels()
    runs = iter(range(100))

    def one_sweep(client):
        store = tmp_path / f"maps{next(runs)}.nc"
        sweep.run(grid, DEFAULT_FIXED, numerics, store, DEFAULT_CHUNK_SIZE, client).close()

    with local_client(workers) as client:  # the sweep's own local cluster, `workers` threads
        # the workers' first task pays for thread-local allocations: one warm-up round; the
        # second core of this VM is noisy, so the best of several rounds
        benchmark.pedantic(
            one_sweep,
            args=(client,),
            rounds=1 if benchmark.disabled else 5,
            warmup_rounds=0 if benchmark.disabled else 1,
            iterations=1,
        )
    # the steps the points took: each its transient as grown until steady, and its window
    with xr.open_dataset(tmp_path / "maps0.nc") as ds:
        per_period = np.round(2 * np.pi / ds.omega / ds.time_step)
        steps = float((per_period * (ds.transient_periods_used + nm.record_periods)).sum())
    record(
        benchmark,
        f"default sweep, {workers} worker{'s' * (workers > 1)} (points/s)",
        spec.n_points,
        "points/s",
    )
    if workers == 1:
        record(benchmark, "default sweep, 1 worker (point-steps/s)", steps, "point-steps/s")


# The hysteresis case of tests/test_continuation.py, at two stop stiffnesses and two slider
# masses: 8 lines (4 up, 4 down) of 21 points, 4 lines a task, so both workers get one
CONTINUATION_GRID = {"omega": np.linspace(40.0, 120.0, 21), "kappa": [3e3, 6e3], "m": [1e3, 1e4]}
CONTINUATION_FIXED = {"E": 0.02, "d": 2.5e-3}
CONTINUATION_NUMERICS = {"transient_periods": 40, "record_periods": 20}


@pytest.mark.parametrize("workers", [1, 2])
def test_continuation_sweep(benchmark, tmp_path, workers):
    grid, numerics = CONTINUATION_GRID, CONTINUATION_NUMERICS
    if benchmark.disabled:
        grid = dict(grid, omega=[60.0, 80.0])
        numerics = {"transient_periods": 1, "record_periods": 2, "max_transient_periods": 1}
    continuation = {"axis": "omega", "direction": "both"}
    chunk = 4 * len(grid["omega"])
    warm_kernels()
    runs = iter(range(100))

    def one_sweep(client):
        store = tmp_path / f"c{next(runs)}.nc"
        sweep.run(
            grid, CONTINUATION_FIXED, numerics, store, chunk, client, continuation=continuation
        ).close()

    with local_client(workers) as client:
        benchmark.pedantic(
            one_sweep,
            args=(client,),
            rounds=1 if benchmark.disabled else 3,
            warmup_rounds=0 if benchmark.disabled else 1,
            iterations=1,
        )
    spec = make_spec(grid, CONTINUATION_FIXED, numerics, continuation=continuation)
    record(
        benchmark,
        f"continuation sweep, {workers} worker{'s' * (workers > 1)} (points/s)",
        spec.n_points,
        "points/s",
    )
