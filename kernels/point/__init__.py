"""One sweep point from start to summaries, one point after the other: the reference
chunk kernel that the lane pool must equal bitwise (numerics §8, §10).

- ``single_run``: :func:`advance`, the loop of HHT steps of one run, split at crossings;
- ``time_step``: a point's time step and step counts (whole steps per drive period);
- ``schedule``: a point's decisions (its start, transient blocks, steady test, window);
- ``summaries``: the reductions of a recorded window (amplitude, period, strobes, …);
- ``chunk``: :func:`run_chunk`, a chunk of points in one Numba call.

Imports the step wing (``kernels.step``) and ``kernels.cancel``."""

from kernels.point.chunk import run_chunk
from kernels.point.schedule import block_steady, carries, finish, first_block, next_block
from kernels.point.single_run import advance
from kernels.point.summaries import (
    N_STROBE_COMPONENTS,
    chunk_outputs,
    detect_period,
    finish_point,
    orbit_scale,
)
from kernels.point.time_step import point_steps, steps_per_period, total_steps

__all__ = [
    "advance",
    "block_steady",
    "carries",
    "chunk_outputs",
    "detect_period",
    "finish",
    "finish_point",
    "first_block",
    "N_STROBE_COMPONENTS",
    "next_block",
    "orbit_scale",
    "point_steps",
    "run_chunk",
    "steps_per_period",
    "total_steps",
]
