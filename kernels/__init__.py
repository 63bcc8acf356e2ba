"""Numba kernels of the beam–slider model: arrays in, arrays out, integer status codes.

``banded``: the operator ℍ and the pivot-free banded LU (NOTES §2, §4);
``hht``: the HHT-α step with the monolithic or staggered contact and slider (NOTES §4–5).
"""

import numba as _numba

# The batched kernel (kernels/block.py) relies on LLVM's SLP vectoriser, which Numba leaves
# off by default. It changes no result: without fastmath LLVM keeps every IEEE operation.
_numba.config.SLP_VECTORIZE = 1
