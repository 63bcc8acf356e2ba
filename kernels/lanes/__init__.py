"""The batched chunk kernel: eight sweep points advanced in lockstep in vector registers,
bitwise equal to ``kernels.point.run_chunk``.

- ``vector``: eight float64 lanes as a value, their loads, stores and arithmetic;
- ``layout``: the block buffer's rows, numbered from the containers' fields;
- ``block``: one HHT step of all lanes of a block;
- ``contacts``: the lanes' contact solve, friction pass and tangent lanes' contacts;
- ``block_events``: the fix-up pass that redoes, lane by lane, a step split at a crossing;
- ``tangents``: a lane's tangent vectors riding in the lanes beside it;
- ``schedule``: how a lane of the pool runs one point's schedule (fill, blocks, window);
- ``pool``: :func:`run_chunk_batched`, a chunk run as a pool of lanes;
- ``cold_compile``: what a second process may compile into the cache meanwhile.

Imports the step and point wings."""

from kernels.lanes.cold_compile import helper_signatures
from kernels.lanes.layout import LANES, buffer_size
from kernels.lanes.pool import run_chunk_batched, run_pool

__all__ = [
    "buffer_size",
    "helper_signatures",
    "LANES",
    "run_chunk_batched",
    "run_pool",
]
