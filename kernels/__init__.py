"""Numba kernels of the beam–slider model: arrays in, arrays out, integer status codes.

``containers``: the named tuples the kernels take and return (model, numerics, constants,
factors, state, statistics, chunk configuration and outputs);
``constants``: a run's constants, factors and initial state (``prepare``);
``hht``: the HHT-α step, written once as small functions, and the single-run loop
``advance`` (numerics §4–5); ``record``: a single run's samples and energy account;
``banded``: the operator ℍ and the pivot-free banded UL (numerics §2, §4);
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

# The face: everything the user layer (sweep/) calls, so that it imports from `kernels` only
# and the modules behind it can move (issue 21). `status` is a table of codes, kept a module.
from kernels import status  # noqa: E402
from kernels.batch import run_chunk_batched, run_pool  # noqa: E402
from kernels.cancel import new_flag  # noqa: E402
from kernels.cold_compile import helper_signatures  # noqa: E402
from kernels.constants import prepare, restart, resume  # noqa: E402
from kernels.containers import (  # noqa: E402
    COLUMN,
    EVENT_COLUMNS,
    FORCING_CONSISTENT,
    FORCING_PAPER,
    PARAM,
    SAMPLE_COLUMNS,
    SCHEME_MONOLITHIC,
    SCHEME_STAGGERED,
    STICK_COLUMNS,
    ChunkConfig,
    ChunkOutputs,
    Lines,
    Model,
    Numerics,
    Record,
    Starts,
    max_contact_force,
    max_penetration,
    new_stats,
    no_events,
    point_model,
)
from kernels.layout import LANES, buffer_size  # noqa: E402
from kernels.record import sample  # noqa: E402
from kernels.reduce import run_chunk  # noqa: E402
from kernels.single_run import advance  # noqa: E402
from kernels.tangent import (  # noqa: E402
    LAMBDA1_SQUARED,
    identity_tangents,
    jacobian,
    new_tangents,
    no_tangents,
    reference_frequency,
)
from kernels.version import KERNELS_HASH, source_hash  # noqa: E402
from kernels.window import (  # noqa: E402
    RESOLVED_CONTACT,
    chunk_outputs,
    contact_resolution,
    point_time_step,
    steps_per_period,
    total_steps,
)

__all__ = [
    "COLUMN", "EVENT_COLUMNS", "FORCING_CONSISTENT", "FORCING_PAPER", "KERNELS_HASH",
    "LAMBDA1_SQUARED", "LANES", "PARAM", "RESOLVED_CONTACT", "SAMPLE_COLUMNS",
    "SCHEME_MONOLITHIC", "SCHEME_STAGGERED", "STICK_COLUMNS", "ChunkConfig", "ChunkOutputs",
    "Lines", "Model", "Numerics", "Record", "Starts", "advance", "buffer_size", "chunk_outputs",
    "contact_resolution", "helper_signatures", "identity_tangents", "jacobian",
    "max_contact_force", "max_penetration", "new_flag", "new_stats", "new_tangents",
    "no_events", "no_tangents", "point_model", "point_time_step", "prepare",
    "reference_frequency", "restart", "resume", "run_chunk", "run_chunk_batched", "run_pool",
    "sample", "source_hash", "status", "steps_per_period", "total_steps",
]  # fmt: skip
