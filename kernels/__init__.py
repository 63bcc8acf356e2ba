"""Numba kernels of the beam–slider model: arrays in, arrays out, integer status codes.

``containers``: the named tuples the kernels take and return (model, numerics, constants,
factors, state, statistics, chunk configuration and outputs);
``constants``: a run's constants, factors and initial state (``prepare``);
``hht``: the HHT-α step, written once as small functions, and the single-run loop
``advance`` (NOTES §4–5); ``record``: a single run's samples and energy account;
``banded``: the operator ℍ and the pivot-free banded UL (NOTES §2, §4);
``window``: a sweep point's time step and the reductions of its recorded window;
``reduce``: a chunk of points one after the other (the reference chunk kernel);
``block``, ``layout``, ``lanes``: the same step for eight points at once, in one flat buffer
and in vector registers; ``batch``: the lane pool that runs a chunk through ``block``;
``cancel``: the stop flag the chunk kernels read between blocks of steps; ``status``: status
codes, with what each means and what to change; ``version``: the kernels' hash, which names
the folder of Numba's on-disk cache.
"""

import numba as _numba

# The batched kernel (kernels/block.py) relies on LLVM's SLP vectoriser, which Numba leaves
# off by default. It changes no result: without fastmath LLVM keeps every IEEE operation.
_numba.config.SLP_VECTORIZE = 1

# Numba's cache checks only a function's own file, so a kernel inlining one from an edited
# file would load stale: each version of the kernels (a hash of all their files) compiles
# into a folder of its own. Numba reads the folder when a cache=True function is decorated,
# so this runs before any kernel module is imported (kernels/version.py).
from kernels import version as _version  # noqa: E402

_version.use_keyed_cache()
