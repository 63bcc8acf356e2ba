"""Point-steps per second of the batched kernel over every sixth point of the default grid
(94 points: every m, κ and d, ω across its range), compilation warmed up: the A/B figure
of README "Performance" . Run it from two checkouts, alternating, e.g.
``PYTHONPATH=/path/to/other/checkout python scripts/batched_throughput.py [k]``, k the
number of Lyapunov exponents (default 0)."""

import sys
import time

import numpy as np

import kernels
from kernels import cancel
from kernels.containers import Lines
from kernels.lanes.pool import run_chunk_batched
from sweep.engine.compute import chunk_config, no_starts
from sweep.spec.defaults import DEFAULT_FIXED, DEFAULT_GRID, DEFAULT_NUMERICS
from sweep.spec.grid import make_spec


def main(k: int) -> float:
    fixed_transient = {"max_transient_periods": DEFAULT_NUMERICS["transient_periods"]}
    numerics = {**DEFAULT_NUMERICS, **fixed_transient, "lyapunov_count": k}
    spec = make_spec(DEFAULT_GRID, DEFAULT_FIXED, numerics)
    nm = spec.numerics
    rows = np.ascontiguousarray(spec.points(0, spec.n_points)[::6])
    n = len(rows)

    def once():
        out = kernels.chunk_outputs(n, nm.record_periods, nm.samples_per_period, nm.M, k)
        lines = Lines(np.arange(n + 1, dtype=np.int64), np.arange(n, dtype=np.int64))
        start = time.perf_counter()
        run_chunk_batched(rows, chunk_config(spec), lines, no_starts(n, nm.M), out,
                          cancel.new_flag())  # fmt: skip
        return time.perf_counter() - start

    once()  # compiled, or loaded from the cache
    periods = nm.transient_periods + nm.record_periods
    steps = kernels.total_steps(
        rows, nm.dt, nm.samples_per_period, nm.M, nm.max_contact_resolution, periods
    ).sum()
    return steps / min(once(), once())


if __name__ == "__main__":
    print(f"{main(int(sys.argv[1]) if len(sys.argv) > 1 else 0):.4e} point-steps/s")
