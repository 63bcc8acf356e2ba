"""One process running the default sweep on one worker, ``rounds`` times after a warm-up;
prints its times as JSON. ``benchmarks/test_bench_workers.py`` starts two at once: what
the machine gives two independent processes."""

import json
import sys
import tempfile
import time
from pathlib import Path

import sweep
from sweep.compute import warm_kernels
from sweep.scheduler import local_client


def main(argv: list[str]) -> None:
    spec = json.loads(argv[0])  # {"grid", "fixed", "numerics", "chunk_size", "rounds"}
    warm_kernels()
    times = []
    with tempfile.TemporaryDirectory() as tmp, local_client(1) as client:
        for i in range(spec["rounds"] + 1):  # the first round warms the worker up
            start = time.perf_counter()
            sweep.run(
                spec["grid"], spec["fixed"], spec["numerics"], Path(tmp) / f"m{i}.nc",
                spec["chunk_size"], client, progress=False,
            ).close()  # fmt: skip
            times.append(time.perf_counter() - start)
    print(json.dumps({"times": times[1:]}))


if __name__ == "__main__":
    main(sys.argv[1:])
