"""Eight float64 lanes as a value: the batched kernel's loads, stores and row arithmetic.

A Numba tuple of eight floats is a value, not memory: carried from one loop iteration to
the next it stays in a vector register, where a lane loop over the block buffer would store
a row and load it back (the store-to-load round trip, not the arithmetic, then sets the pace
of the banded solve's recurrences). :func:`lanewise` turns a scalar ``inline`` function of
the step (``kernels.step.banded``, ``kernels.step.hht``) into the same function of eight lanes, so
the batched kernel does, element by element, the arithmetic of the single-run kernel.

:func:`get` and :func:`put` read and write the buffer without Numba's negative-index
wraparound: where LLVM cannot prove an offset non-negative that select stays in the loop,
per element, and nothing around it vectorises. The batched kernel's offsets are sums of
non-negative terms.
"""

import ast
import copy
import inspect
import textwrap

from llvmlite import ir

from kernels.jit import intrinsic, njit, types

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


@intrinsic
def align_frame(typingctx):
    """A 64-byte aligned slot in the calling function's frame, kept by an empty asm
    statement, so that LLVM aligns the whole frame to 64 bytes (a frame pointer, then
    ``and rsp, -64``) and with it the spill slots of the 8-lane tuples. Without it the
    frame is aligned to 16 only: LLVM spills the 32-byte AVX2 halves with unaligned moves,
    a quarter of them split across two cache lines, and a reload that must be forwarded from
    a split store stalls. Whether a slot splits depends on the callers' frames, so without
    the alignment the step's speed would hang on how its callers happen to be laid out."""

    def codegen(context, builder, sig, args):
        with builder.goto_entry_block():
            slot = builder.alloca(ir.ArrayType(ir.IntType(8), 64))
            slot.align = 64
        builder.asm(ir.FunctionType(ir.VoidType(), [slot.type]), "", "r", [slot], True)
        return context.get_dummy_value()

    return types.void(), codegen


@njit(inline="always")
def add(B, o, x):
    """B[o] += x, as :func:`get`."""
    put(B, o, get(B, o) + x)


@intrinsic
def load(typingctx, B, o):
    """B[o : o+8] as a tuple, as :func:`get` lane by lane (an intrinsic, not an inline
    function: Numba's IR inlining of the step's hundreds of loads was much of its compile)."""
    if not _flat_array_and_index(B, o):
        return None
    row = types.UniTuple(B.dtype, WIDTH)

    def codegen(context, builder, sig, args):
        ary = context.make_array(sig.args[0])(context, builder, args[0])
        at = [builder.add(args[1], context.get_constant(sig.args[1], c)) for c in range(WIDTH)]
        values = [builder.load(builder.gep(ary.data, [i], inbounds=True)) for i in at]
        return context.make_tuple(builder, row, values)

    return row(B, o), codegen


@intrinsic
def store(typingctx, B, o, x):
    """B[o : o+8] = x, as :func:`put` lane by lane."""
    if not _flat_array_and_index(B, o):
        return None
    if not (isinstance(x, types.UniTuple) and x.count == WIDTH):
        return None

    def codegen(context, builder, sig, args):
        ary = context.make_array(sig.args[0])(context, builder, args[0])
        for c in range(WIDTH):
            i = builder.add(args[1], context.get_constant(sig.args[1], c))
            value = context.cast(
                builder, builder.extract_value(args[2], c), sig.args[2].dtype, sig.args[0].dtype
            )
            builder.store(value, builder.gep(ary.data, [i], inbounds=True))
        return context.get_dummy_value()

    return types.void(B, o, x), codegen


@njit(inline="always")
def plus(a, b):
    """a + b (a scalar step for :func:`lanewise`)."""
    return a + b


@njit(inline="always")
def minus(a, b):
    """a − b (a scalar step for :func:`lanewise`)."""
    return a - b


def lanewise(scalar, outputs: int = 0):
    """``scalar(a, b, …)`` of floats → the same of 8-tuples, lane by lane.

    Each lane runs ``scalar``'s own expressions unchanged, so its result is bitwise the
    scalar one. A straight-line ``scalar`` (assignments to names, then one return: every
    function the step maps) is written out once per lane, its names suffixed by the lane
    (:func:`_written_out`); any other is called once per lane. Both give the same code, but
    a call is one more Numba IR inline (``inline="always"``), and the step's hundreds of
    them would dominate its cold compile. For a ``scalar`` that returns ``outputs`` values, the
    lanes'
    results are regrouped into ``outputs`` 8-tuples, one per value.
    """
    py = scalar.py_func
    source = _written_out(py, outputs)
    namespace = dict(py.__globals__)
    if source is None:
        n = py.__code__.co_argcount
        names = [f"x{j}" for j in range(n)]
        calls = [
            "scalar(" + ", ".join(f"{x}[{lane}]" for x in names) + ")" for lane in range(WIDTH)
        ]
        if outputs:
            body = "".join(f"    r{lane} = {call}\n" for lane, call in enumerate(calls))
            groups = (
                "(" + ", ".join(f"r{lane}[{j}]" for lane in range(WIDTH)) + ",)"
                for j in range(outputs)
            )
            body += f"    return ({', '.join(groups)},)\n"
        else:
            body = f"    return ({', '.join(calls)},)\n"
        source = f"def vector({', '.join(names)}):\n{body}"
        namespace = {"scalar": scalar}
    exec(source, namespace)  # noqa: S102
    vector = namespace["vector"]
    vector.__name__ = vector.__qualname__ = f"{scalar.__name__}_lanes"
    vector.__doc__ = f"{scalar.__name__} on {WIDTH} lanes (kernels.lanes.vector.lanewise)."
    return njit(inline="always")(vector)


def _written_out(py, outputs: int) -> str | None:
    """The source of ``py`` on WIDTH lanes with its body repeated per lane (argument ``a``
    read as ``a__l = a[l]``, every local name ``n`` renamed ``n__l``), or None where its
    body is not straight-line or its return does not hold ``outputs`` values (0: one)."""
    fn = ast.parse(textwrap.dedent(inspect.getsource(py))).body[0]
    body = fn.body
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
        body = body[1:]  # the docstring
    if not body or not isinstance(body[-1], ast.Return) or body[-1].value is None:
        return None
    args = [a.arg for a in fn.args.args]
    local = set(args)
    for statement in body[:-1]:
        if not isinstance(statement, ast.Assign) or len(statement.targets) != 1:
            return None
        target = statement.targets[0]
        names = target.elts if isinstance(target, ast.Tuple) else [target]
        if not all(isinstance(name, ast.Name) for name in names):
            return None
        local.update(name.id for name in names)
    result = body[-1].value
    if isinstance(result, ast.Tuple) != bool(outputs) or (outputs and len(result.elts) != outputs):
        return None

    class _Lane(ast.NodeTransformer):
        def __init__(self, lane):
            self.lane = lane

        def visit_Name(self, node):
            if node.id not in local:
                return node  # a global: math, another kernel function, a constant
            return ast.copy_location(ast.Name(f"{node.id}__{self.lane}", node.ctx), node)

    lines, results = [], []
    for lane in range(WIDTH):
        rename = _Lane(lane)
        lines += [f"{a}__{lane} = {a}[{lane}]" for a in args]
        lines += [ast.unparse(rename.visit(copy.deepcopy(s))) for s in body[:-1]]
        results.append(rename.visit(copy.deepcopy(result)))
    if outputs:
        groups = (
            "(" + ", ".join(ast.unparse(r.elts[j]) for r in results) + ",)" for j in range(outputs)
        )
        lines.append(f"return ({', '.join(groups)},)")
    else:
        lines.append("return (" + ", ".join(ast.unparse(r) for r in results) + ",)")
    return f"def vector({', '.join(args)}):\n" + "".join(f"    {line}\n" for line in lines)
