"""Eight float64 lanes held in registers: the carried rows of the batched banded solve.

The forward and back sweeps of ``banded.lu_solve`` are recurrences: row i needs rows i−1
and i−2. Written as lane loops over the block buffer, each row reloads its neighbours from
memory just after storing them, and the store-to-load round trip (not the arithmetic) sets
the pace. A Numba tuple of eight floats is a value, not memory: carried from one row to the
next it stays in a vector register, and each row costs one multiply and one subtract of
latency. The operations are written element by element, in the order of ``lu_solve``, so the
results are bitwise those of the single-run kernel (no fastmath, no reassociation).
"""

from numba import njit, types
from numba.extending import intrinsic

WIDTH = 8  # kernels.batch.LANES; each function below spells out its eight elements


@intrinsic
def get(typingctx, B, o):
    """B[o] for a 1-d float64 array and an index known to be ≥ 0.

    Numba wraps a signed index that might be negative (o < 0 → o + n); where LLVM cannot
    prove o ≥ 0 that select stays in the loop, per element, and no loop around it can
    vectorise. The batched kernel's offsets are sums of non-negative terms, so it reads
    and writes through these two accessors instead (no wraparound, and, as everywhere in
    Numba by default, no bounds check).
    """
    if not (isinstance(B, types.Array) and B.ndim == 1 and isinstance(o, types.Integer)):
        return None

    def codegen(context, builder, sig, args):
        ary = context.make_array(sig.args[0])(context, builder, args[0])
        return builder.load(builder.gep(ary.data, [args[1]], inbounds=True))

    return B.dtype(B, o), codegen


@intrinsic
def put(typingctx, B, o, x):
    """B[o] = x, as :func:`get`."""
    if not (isinstance(B, types.Array) and B.ndim == 1 and isinstance(o, types.Integer)):
        return None

    def codegen(context, builder, sig, args):
        ary = context.make_array(sig.args[0])(context, builder, args[0])
        value = context.cast(builder, args[2], sig.args[2], sig.args[0].dtype)
        builder.store(value, builder.gep(ary.data, [args[1]], inbounds=True))
        return context.get_dummy_value()

    return types.void(B, o, x), codegen


@njit(inline="always")
def add(B, o, x):
    """B[o] += x, as :func:`get`."""
    put(B, o, get(B, o) + x)


@njit(inline="always")
def load(B, o):
    """B[o : o+8] as a tuple."""
    return (
        get(B, o),
        get(B, o + 1),
        get(B, o + 2),
        get(B, o + 3),
        get(B, o + 4),
        get(B, o + 5),
        get(B, o + 6),
        get(B, o + 7),
    )


@njit(inline="always")
def store(B, o, x):
    """B[o : o+8] = x."""
    for c in range(WIDTH):
        put(B, o + c, x[c])


@njit(inline="always")
def mul(a, b):
    """a·b."""
    return (
        a[0] * b[0],
        a[1] * b[1],
        a[2] * b[2],
        a[3] * b[3],
        a[4] * b[4],
        a[5] * b[5],
        a[6] * b[6],
        a[7] * b[7],
    )


@njit(inline="always")
def sub_mul(a, b, c):
    """a − b·c."""
    return (
        a[0] - b[0] * c[0],
        a[1] - b[1] * c[1],
        a[2] - b[2] * c[2],
        a[3] - b[3] * c[3],
        a[4] - b[4] * c[4],
        a[5] - b[5] * c[5],
        a[6] - b[6] * c[6],
        a[7] - b[7] * c[7],
    )


@njit(inline="always")
def sub_mul2(a, b, c, e, f):
    """(a − b·c) − e·f: one row of either sweep, the far neighbour c subtracted first."""
    return (
        (a[0] - b[0] * c[0]) - e[0] * f[0],
        (a[1] - b[1] * c[1]) - e[1] * f[1],
        (a[2] - b[2] * c[2]) - e[2] * f[2],
        (a[3] - b[3] * c[3]) - e[3] * f[3],
        (a[4] - b[4] * c[4]) - e[4] * f[4],
        (a[5] - b[5] * c[5]) - e[5] * f[5],
        (a[6] - b[6] * c[6]) - e[6] * f[6],
        (a[7] - b[7] * c[7]) - e[7] * f[7],
    )
