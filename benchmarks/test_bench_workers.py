"""Two workers against what this machine gives two independent processes.

One run measures the default sweep on one worker and on two (this process's local
cluster), and two processes each running it on one worker at the same time. The machine's
factor is 2 × t(1 worker) / t(each of the pair); the sweep's is t(1) / t(2 workers); the
ratio of the two, t(pair) / (2 t(2 workers)), is the share of the machine two workers get.
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from benchmarks.conftest import RESULTS
from benchmarks.one_sweep import sweep_times
from sweep.engine.compute import warm_kernels
from sweep.spec.defaults import DEFAULT_CHUNK_SIZE, DEFAULT_FIXED, DEFAULT_GRID, DEFAULT_NUMERICS

ROOT = Path(__file__).resolve().parent.parent


def pair_times(spec: dict) -> list[list[float]]:
    """Each of two processes' sweep times, both started at once."""
    args = [sys.executable, "-m", "benchmarks.one_sweep", json.dumps(spec)]
    procs = [subprocess.Popen(args, cwd=ROOT, stdout=subprocess.PIPE, text=True) for _ in "ab"]
    outs = [p.communicate(timeout=1800)[0] for p in procs]
    assert [p.returncode for p in procs] == [0, 0]
    return [json.loads(out.strip().splitlines()[-1])["times"] for out in outs]


def test_two_workers_against_two_processes(benchmark, tmp_path):
    grid, numerics, rounds = DEFAULT_GRID, DEFAULT_NUMERICS, 3
    if benchmark.disabled:  # a quick pass through the same code
        grid = dict(DEFAULT_GRID, omega=[60.0, 90.0, 120.0])
        numerics = dict(DEFAULT_NUMERICS, transient_periods=1, record_periods=2)
        rounds = 1
    spec = {"grid": grid, "fixed": DEFAULT_FIXED, "numerics": numerics,
            "chunk_size": DEFAULT_CHUNK_SIZE, "rounds": rounds}  # fmt: skip
    warm_kernels()
    one = min(sweep_times(spec, 1, tmp_path))
    two = min(sweep_times(spec, 2, tmp_path))
    pair = pair_times(spec)
    # the pair's rounds overlap (both started at once): each one's mean is its share
    each = float(np.mean([np.mean(times) for times in pair]))
    assert one > 0 and two > 0 and each > 0
    machine, workers = 2 * one / each, one / two
    share = workers / machine
    benchmark.extra_info.update(machine=machine, workers=workers, share=share)
    if not benchmark.disabled:
        RESULTS["default sweep: 1 worker / 2 workers (x)"] = (workers, "x")
        RESULTS["default sweep: two 1-worker processes at once (x)"] = (machine, "x")
        RESULTS["default sweep: 2 workers' share of the machine (ratio)"] = (share, "")
    benchmark.pedantic(lambda: None, rounds=1, iterations=1)  # the figures are above
