"""One chunk of grid points: the Numba kernel, then the spectral reductions right after it.

This is the function a dask task runs; it takes the spec's JSON (small, picklable) and a
range of flat point numbers, and returns only per-point summaries.
"""

from __future__ import annotations

import numpy as np

from kernels import cancel, window
from kernels.batch import run_chunk_batched
from kernels.containers import ChunkConfig, ChunkOutputs
from sweep import params
from sweep.grid import SweepSpec, make_spec
from sweep.limits import NO_LIMITS
from sweep.reductions import spectral_reductions
from sweep.variables import extra_size


class Cancelled(Exception):
    """A chunk stopped part-way because its sweep was interrupted; nothing of it is kept."""


# Stop flags of the sweeps running in this process, by run token (``engine.run`` makes one
# per sweep). A task in a thread of the in-process cluster finds its sweep's flag here and
# its kernel returns within a block of steps of Ctrl-C; a task in another process finds
# none and runs to the end (its client no longer waits for it).
STOP_FLAGS: dict[str, np.ndarray] = {}


def chunk_config(spec: SweepSpec) -> ChunkConfig:
    """What every point of a chunk of this sweep shares (``kernels.containers``)."""
    nm, fixed = spec.numerics, spec.fixed
    return ChunkConfig(
        E=fixed["E"],
        g1=fixed["g1"],
        g2=fixed["g2"],
        x0=fixed["x0"],
        xdot0=fixed["xdot0"],
        a2=fixed["a2"],
        M=nm["M"],
        scheme=params.SCHEMES[nm["scheme"]],
        forcing=params.FORCINGS[nm["forcing"]],
        alpha=nm["alpha"],
        dt=nm["dt"],
        transient_periods=nm["transient_periods"],
        record_periods=nm["record_periods"],
        samples_per_period=nm["samples_per_period"],
        period_max=nm["period_max"],
        period_tol=nm["period_tol"],
        max_resolution=nm["max_contact_resolution"],
    )


# the kernel's per-point outputs that are map variables under the same names
PER_POINT = ChunkOutputs._fields[: ChunkOutputs._fields.index("tips")]


def compute_points(spec: SweepSpec, points: np.ndarray, stop: np.ndarray | None = None) -> dict:
    """Every map variable for the given (omega, m, kappa, d) rows.

    ``stop`` (a ``kernels.cancel`` flag) raised while the kernel runs makes it return early
    and this raise :class:`Cancelled`.
    """
    nm = spec.numerics
    R, S = nm["record_periods"], nm["samples_per_period"]
    out = window.chunk_outputs(points.shape[0], R, S)
    flag = cancel.new_flag() if stop is None else stop
    if run_chunk_batched(np.ascontiguousarray(points, dtype=float), chunk_config(spec), out, flag):
        raise Cancelled("the chunk was stopped part-way (the sweep was interrupted)")
    result = {name: getattr(out, name) for name in PER_POINT}
    spectral = spectral_reductions(out.tips, nm)
    result["spectrum"] = spectral["spectrum"]
    result["noise_fraction"] = spectral["noise_fraction"]
    result["dominant_frequency"] = spectral["dominant_order"] * points[:, 0]
    result["period"] = out.periods
    result["strobe_tip"] = out.strobe[:, R + 1 - extra_size(nm, "strobe") :, 0].copy()
    result["status"] = out.codes
    return result


def warm_kernels() -> tuple[float, bool]:
    """Compile the sweep's kernels, or load them from Numba's on-disk cache, once.

    Returns (seconds, loaded_from_cache). A tiny chunk exercises every kernel a sweep
    calls, so no task pays for compilation afterwards.
    """
    import time

    start = time.perf_counter()
    spec = make_spec(
        {"omega": [100.0]},
        {},
        {"transient_periods": 0, "record_periods": 2, "samples_per_period": 8, "max_order": 2},
    )
    compute_points(spec, spec.points(0, 1))
    hits = sum(run_chunk_batched.stats.cache_hits.values())
    return time.perf_counter() - start, hits > 0


def compute_chunk(spec_json: str, start: int, stop: int, run_token: str = "") -> dict:
    """Task body: rebuild the spec from its JSON, compute points start … stop−1.

    ``run_token`` names the sweep's stop flag in :data:`STOP_FLAGS` (if this task runs in
    the sweep's own process).
    """
    import json

    import numba

    numba.set_num_threads(1)  # one core per task: dask already runs tasks in parallel
    data = json.loads(spec_json)
    spec = make_spec(data["grid"], data["fixed"], data["numerics"], NO_LIMITS)  # checked
    return compute_points(spec, spec.points(start, stop), STOP_FLAGS.get(run_token))
