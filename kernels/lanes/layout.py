"""The batched kernel's block buffer: its rows, numbered from the containers' fields.

A block is LANES sweep points advanced in lockstep. All of its constants, state and
statistics live in ONE flat, 64-byte aligned buffer, structure of arrays
with the lane index innermost: row ``r`` of lane ``l`` is ``B[r * LANES + l]``, and node
``i``'s field ``f`` of lane ``l`` is ``B[(N_HEADER + i * NV + f) * LANES + l]``. Offsets that
are compile-time multiples of LANES let LLVM prove that lane groups never overlap and
vectorise each operation over the lanes; separate arrays defeat that, since Numba cannot
tell LLVM they do not alias (``kernels.lanes.block``).

The header rows are the fields of ``containers.Constants``, then the scalar fields of
``containers.State`` a lane carries, its non-finite flag and new contact force, then the fields of
``containers.Stats``; ``ROW.<field>`` is a row's number. :func:`lane` and :func:`set_lane`
read and write one lane's value of a row (the pool's bookkeeping); the step reads whole
rows as 8-tuples. :func:`lane_stats` and :func:`set_lane_stats` move a lane's ``Stats``.
"""

from typing import NamedTuple

from kernels.containers import Constants, Stats
from kernels.jit import njit
from kernels.lanes import vector as lanes
from kernels.lanes.vector import get, put

LANES = lanes.WIDTH  # 8: one AVX-512 vector of float64; a block's state (~23 KiB) stays in L1

# the scalars of containers.State a lane carries (u, v, a are node rows; the step count
# is the pool's; a sweep keeps no energy account)
LANE_STATE = ("x", "xd", "xa", "fc", "xprev", "cos", "sin", "g_old", "p2_old")
# beside the state: 1.0 once the lane's state has left float64 (status NONFINITE), and
# the new contact force, handed from the contact solve to the slider through memory; for
# tangent lanes (kernels.step.tangent), the gap predictor p and gap of every lane, the lane whose
# branch a tangent lane follows and 1.0 on a tangent lane; then what the fix-up pass of an
# event step needs (kernels.lanes.block_events.redo_events): the drive phase and old drive terms at
# the
# step's start and 1.0 on a lane whose gap crossed a stop (it and its tangent lanes keep
# their start state, events.kept); then the rail's terms of the step (numerics §14, its
# friction stick or slip and the gap's rate pv with the tip's predictors, which tangent
# lanes follow). In rows of the one buffer, not a separate array, so that LLVM still
# vectorises the step
LANE_EXTRA = (
    "bad", "fc_new", "p", "gap", "follow", "tangent",
    "cos0", "sin0", "g_prev", "p2_prev", "candidate",
    "pv", "rail", "d_x", "d_v", "stick", "x_stick", "hold", "u0_pred", "v0_pred", "taken",
)  # fmt: skip
HEADER = (*Constants._fields, *LANE_STATE, *LANE_EXTRA, *Stats._fields)
Rows = NamedTuple("Rows", [(name, int) for name in HEADER])
ROW = Rows(*range(len(HEADER)))
N_HEADER = len(HEADER)
FIRST_CONSTANT, FIRST_STATS, N_STATS = ROW[0], ROW.steps, len(Stats._fields)


class NodeRows(NamedTuple):
    """The rows of one beam node: displacement, velocity, acceleration, the first sweep's
    y, w = S⁻¹e₀, the five UL factors ul[0 … 4, i] of banded.ul_factor, forcing shapes."""

    u: int
    v: int
    a: int
    y: int
    w: int
    f0: int
    f1: int
    f2: int
    f3: int
    f4: int
    fa: int
    fb: int


NODE = NodeRows(*range(len(NodeRows._fields)))
NV = len(NodeRows._fields)


@njit(cache=True)
def buffer_size(M: int) -> int:
    """Floats in the block buffer of an M-node beam."""
    return (N_HEADER + NV * M) * LANES


@njit(inline="always")
def lane(B, row, l):
    """Lane l's value of header row ``row``."""
    return get(B, row * LANES + l)


@njit(inline="always")
def set_lane(B, row, l, x):
    """Set lane l's value of header row ``row``."""
    put(B, row * LANES + l, x)


def _gather(cls, first):
    """An inline function ``(B, l) → cls`` of lane l's rows first … first + len(fields)."""
    fields = ", ".join(f"lane(B, {first + j}, l)" for j in range(len(cls._fields)))
    namespace = {"lane": lane, "cls": cls}
    exec(f"def gather(B, l):\n    return cls({fields})\n", namespace)  # noqa: S102
    gather = namespace["gather"]
    gather.__name__ = gather.__qualname__ = f"lane_{cls.__name__.lower()}"
    return njit(inline="always")(gather)


def _scatter(cls, first):
    """An inline function ``(B, l, values: cls)`` writing lane l's rows first … ."""
    body = "".join(
        f"    set_lane(B, {first + j}, l, values[{j}])\n" for j in range(len(cls._fields))
    )
    namespace = {"set_lane": set_lane}
    exec(f"def scatter(B, l, values):\n{body}", namespace)  # noqa: S102
    scatter = namespace["scatter"]
    scatter.__name__ = scatter.__qualname__ = f"set_lane_{cls.__name__.lower()}"
    return njit(inline="always")(scatter)


lane_constants = _gather(Constants, FIRST_CONSTANT)  # a lane's containers.Constants
lane_stats = _gather(Stats, FIRST_STATS)  # a lane's containers.Stats
set_lane_stats = _scatter(Stats, FIRST_STATS)  # write a lane's Stats
