"""Branch-free selection for the eight-lane step: one LLVM ``select`` where Numba would
branch."""

from kernels.jit import intrinsic, types


@intrinsic
def choose(typingctx, flag, a, b):
    """``a if flag else b`` for floats, as one LLVM select: Numba lowers a conditional
    expression to branches, eight of them for a row of the step's lanes, where a select
    of eight lanes is one vector instruction."""
    if not (isinstance(flag, types.Boolean) and a == b and isinstance(a, types.Float)):
        return None

    def codegen(context, builder, sig, args):
        return builder.select(args[0], args[1], args[2])

    return a(flag, a, b), codegen
