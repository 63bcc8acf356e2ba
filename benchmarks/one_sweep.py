"""The default sweep timed on a local cluster, ``rounds`` times after a warm-up round.

Run as ``python -m benchmarks.one_sweep SPEC`` it is one process running the sweep on one
worker and printing its times as JSON: ``benchmarks/test_bench_workers.py`` starts two at
once, what the machine gives two independent processes, and times the same sweep on one and
two workers in its own process with :func:`sweep_times`."""

import json
import sys
import tempfile
import time
from pathlib import Path

import sweep
from sweep.engine.compute import warm_kernels
from sweep.engine.scheduler import local_client


def sweep_times(spec: dict, workers: int, folder: Path) -> list[float]:
    """Seconds of each of ``spec["rounds"]`` sweeps (``spec``: grid, fixed, numerics,
    chunk_size, rounds) on ``workers`` threads, after one that warms the workers up."""
    times = []
    with local_client(workers) as client:
        for i in range(spec["rounds"] + 1):
            start = time.perf_counter()
            sweep.run(
                spec["grid"], spec["fixed"], spec["numerics"], folder / f"w{workers}_{i}.nc",
                spec["chunk_size"], client, progress=False,
            ).close()  # fmt: skip
            times.append(time.perf_counter() - start)
    return times[1:]


def main(argv: list[str]) -> None:
    spec = json.loads(argv[0])
    warm_kernels()
    with tempfile.TemporaryDirectory() as tmp:
        print(json.dumps({"times": sweep_times(spec, 1, Path(tmp))}))


if __name__ == "__main__":
    main(sys.argv[1:])
