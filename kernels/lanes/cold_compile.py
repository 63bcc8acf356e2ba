"""What of the batched kernel a second process may compile into Numba's on-disk cache while
this one types ``pool.run_pool`` (``sweep/engine/warmup.py`` runs that process).

Numba compiles a kernel and everything it calls in one thread. The eight-lane step
(``block._rest_of_step``) and the fix-up pass of contact events (``block_events.redo_events``) are
about half of ``run_pool``'s cold compile, are ``cache=True``, and take only arrays,
integers, tuples and booleans, so they can be compiled from their signatures alone.
"""

from kernels.jit import types
from kernels.lanes import block, block_events


def helper_signatures(tangents: bool, rail: bool = False) -> list[tuple[object, tuple]]:
    """(dispatcher, signature) of each function a helper compiles, in its order, exactly as
    ``run_pool`` calls them: the block buffer and the fix-up scratch are 1-d C arrays of
    float64 (``np.zeros`` and its slices), M and f_lo int64, the drive phase two 8-tuples of
    float64 (``block.step``), ``tangents`` and ``rail`` each a boolean or None
    (``block.step``'s versions: with tangent lanes or not, with the rail's terms or not).
    ``constants.prepare`` is not among them: ``run_pool`` needs it first."""
    B = types.Array(types.float64, 1, "C")
    lanes = types.UniTuple(types.float64, block.LANES)
    mode = types.boolean if tangents else types.none
    rail_mode = types.boolean if rail else types.none
    head = (B, types.int64, types.boolean, types.int64, lanes, lanes)
    return [
        (block._rest_of_step, (*head, mode, rail_mode)),
        (block_events.redo_events, (B, types.int64, B, types.Array(types.int64, 1, "C"))),
    ]
