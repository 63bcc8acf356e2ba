"""Eight float64 lanes as a value: the batched kernel's loads, stores and row arithmetic.

A Numba tuple of eight floats is a value, not memory: carried from one loop iteration to
the next it stays in a vector register, where a lane loop over the block buffer would store
a row and load it back (the store-to-load round trip, not the arithmetic, then sets the pace
of the banded solve's recurrences). :func:`lanewise` turns a scalar ``inline`` function of
the step (``kernels.banded``, ``kernels.hht``) into the same function of eight lanes, so
the batched kernel does, element by element, the arithmetic of the single-run kernel.

:func:`get` and :func:`put` read and write the buffer without Numba's negative-index
wraparound: where LLVM cannot prove an offset non-negative that select stays in the loop,
per element, and nothing around it vectorises. The batched kernel's offsets are sums of
non-negative terms.
"""

from numba import njit, types
from numba.extending import intrinsic

WIDTH = 8  # one AVX-512 vector of float64


def _flat_array_and_index(B, o):
    return isinstance(B, types.Array) and B.ndim == 1 and isinstance(o, types.Integer)


@intrinsic
def get(typingctx, B, o):
    """B[o] for a 1-d array and an index known to be ≥ 0 (no wraparound, no bounds check,
    as everywhere in Numba by default)."""
    if not _flat_array_and_index(B, o):
        return None

    def codegen(context, builder, sig, args):
        ary = context.make_array(sig.args[0])(context, builder, args[0])
        return builder.load(builder.gep(ary.data, [args[1]], inbounds=True))

    return B.dtype(B, o), codegen


@intrinsic
def put(typingctx, B, o, x):
    """B[o] = x, as :func:`get`."""
    if not _flat_array_and_index(B, o):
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
def plus(a, b):
    """a + b (a scalar step for :func:`lanewise`)."""
    return a + b


def lanewise(scalar, outputs: int = 0):
    """``scalar(a, b, …)`` of floats → the same of 8-tuples, lane by lane.

    The generated body is ``(scalar(a[0], b[0], …), …, scalar(a[7], b[7], …))``: each lane
    runs ``scalar`` unchanged, so its result is bitwise the scalar one. For a ``scalar``
    that returns ``outputs`` values, the lanes' results are regrouped into ``outputs``
    8-tuples, one per value.
    """
    n = scalar.py_func.__code__.co_argcount
    names = [f"x{j}" for j in range(n)]
    calls = ["scalar(" + ", ".join(f"{x}[{lane}]" for x in names) + ")" for lane in range(WIDTH)]
    if outputs:
        body = "".join(f"    r{lane} = {call}\n" for lane, call in enumerate(calls))
        groups = (
            "(" + ", ".join(f"r{lane}[{j}]" for lane in range(WIDTH)) + ",)" for j in range(outputs)
        )
        body += f"    return ({', '.join(groups)},)\n"
    else:
        body = f"    return ({', '.join(calls)},)\n"
    namespace = {"scalar": scalar}
    exec(f"def vector({', '.join(names)}):\n{body}", namespace)  # noqa: S102
    vector = namespace["vector"]
    vector.__name__ = vector.__qualname__ = f"{scalar.__name__}_lanes"
    vector.__doc__ = f"{scalar.__name__} on {WIDTH} lanes (kernels.lanes.lanewise)."
    return njit(inline="always")(vector)
