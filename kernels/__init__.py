"""Numba kernels of the beam–slider model: arrays in, arrays out, integer status codes.

``banded``: the operator ℍ and the pivot-free banded UL (NOTES §2, §4);
``hht``: the HHT-α step with the monolithic or staggered contact and slider (NOTES §4–5);
``window``: a sweep point's time step and the reductions of its recorded window;
``reduce``: a chunk of points one after the other (the reference chunk kernel);
``block``, ``lanes``: the same step for eight points at once, in vector registers;
``batch``: the lane pool that runs a chunk through ``block``; ``cancel``: the stop flag the
chunk kernels read between blocks of steps; ``status``: status codes.
"""

import numba as _numba

# The batched kernel (kernels/block.py) relies on LLVM's SLP vectoriser, which Numba leaves
# off by default. It changes no result: without fastmath LLVM keeps every IEEE operation.
_numba.config.SLP_VECTORIZE = 1
