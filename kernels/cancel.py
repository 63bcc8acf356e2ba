"""A stop flag that another thread can raise while a kernel runs (issue: prompt Ctrl-C).

The sweep's kernels run in worker threads with the GIL released, where Python cannot
interrupt them. ``run_chunk_batched`` reads ``flag[0]`` between blocks of steps (at most
``hht.PHASE_RESYNC`` steps, well under a millisecond) and returns early when it is non-zero;
the caller then throws the unfinished chunk away. The read is an atomic load, so LLVM can
neither hoist it out of the loop nor assume the kernel's own stores leave it unchanged.
"""

import numpy as np
from llvmlite import ir

from kernels.jit import intrinsic, types


def new_flag() -> np.ndarray:
    """A fresh flag: one int64, 0 = run, anything else = stop."""
    return np.zeros(1, dtype=np.int64)


@intrinsic
def raised(typingctx, flag):
    """True when ``flag[0]`` is non-zero, read with a monotonic atomic load."""
    if not (isinstance(flag, types.Array) and flag.ndim == 1 and flag.dtype == types.int64):
        return None

    def codegen(context, builder, sig, args):
        ary = context.make_array(sig.args[0])(context, builder, args[0])
        value = builder.load_atomic(ary.data, "monotonic", 8)
        return builder.icmp_signed("!=", value, ir.Constant(value.type, 0))

    return types.boolean(flag), codegen
