"""One HHT step of all the lanes of a block buffer (numerics §4–5), in vector registers.

:func:`step` is :func:`kernels.point.single_run.advance`'s loop body for LANES runs in lockstep,
each with
its own constants and factors (``kernels.lanes.layout`` places them in one flat buffer). It calls
the very functions ``advance`` calls: per lane, the drive phase, the gap predictor, the
contact solve, the slider and the statistics of ``kernels.step.hht``; per node, the rows of ℍ,
the UL sweeps and the Newmark updates of ``kernels.step.banded`` and ``kernels.step.hht``, mapped
over the lanes as 8-tuples (``vector.lanewise``), which LLVM keeps in vector registers. So
every lane's results are bitwise those of the single-run kernel by construction
(``tests/test_batch.py`` checks it). Its two passes over the nodes: clamp to tip, the
bracket, the stencil row and the first sweep of ẑ = S⁻¹r (only y is stored); then, from the
tip, ẑ₀ and the contact, and the second sweep with each node's update as its ẑ_i arrives.
:func:`last_step` is the step that ends a block of the pool, the only one where a lane's
drive phase can be recomputed exactly (``hht.PHASE_RESYNC``).
"""

from kernels.jit import njit
from kernels.lanes import vector as lanes
from kernels.lanes.contacts import (  # noqa: F401 (_any, _row for block_events)
    ZEROS,
    _any,
    _row,
    _set_row,
    elastic_contact,
    lane_contact,
    put_contact,
    tangent_contacts,
)
from kernels.lanes.layout import FIRST_STATS, LANES, N_HEADER, NODE, NV, ROW, lane, set_lane
from kernels.lanes.vector import align_frame, lanewise, load, store
from kernels.step import banded, events, hht

# the step's per-node arithmetic (kernels.step.banded, kernels.step.hht) on eight lanes
row_free0, row_free1, row_interior, row_clamp, row_last = (
    lanewise(f)
    for f in (
        banded.row_free0,
        banded.row_free1,
        banded.row_interior,
        banded.row_clamp,
        banded.row_last,
    )
)
sweep_row, sweep_row_end = lanewise(banded.sweep_row), lanewise(banded.sweep_row_end)
back_row, back_row_tip = lanewise(banded.back_row), lanewise(banded.back_row_tip)
back_row_next = lanewise(banded.back_row_next)
bracket, add_forcing = lanewise(hht.bracket), lanewise(hht.add_forcing)
new_acceleration = lanewise(hht.new_acceleration)
newmark_u, newmark_v = lanewise(hht.newmark_u), lanewise(hht.newmark_v)
plus, minus = lanewise(lanes.plus), lanewise(lanes.minus)
# the step's per-run arithmetic (kernels.step.hht), once per lane, on eight lanes
rotate_phase = lanewise(hht.rotate_phase, outputs=2)
drive = lanewise(hht.drive, outputs=6)
contact_row = lanewise(hht.contact_row)
tip_predictor = lanewise(hht.tip_predictor)
gap_staggered = lanewise(hht.gap_staggered)
still_bad, contact_factor = lanewise(hht.still_bad), lanewise(hht.contact_factor)
slider_monolithic = lanewise(hht.slider_monolithic, outputs=3)
slider_paper = lanewise(hht.slider_paper, outputs=3)
stuck = lanewise(hht.stuck, outputs=3)
stuck_step = lanewise(hht.stuck_step)
slider_staggered = lanewise(hht.slider_staggered, outputs=4)
accumulate = lanewise(hht.accumulate, outputs=12)
event_candidate = lanewise(events.event_candidate)
kept = lanewise(events.kept)
KEEP_NONE = ZEROS  # no lane keeps its start state (block._second_pass)
# The step allocates nothing, so it is compiled without Numba's reference counting: with it,
# every step took B's count up and down around the call of _rest_of_step and around the
# rail's contact stage (whose branches the pruning of those pairs does not see through),
# each an atomic operation and a call, across which every live vector register is spilled.
REFCOUNTS = False


@njit(inline="always")
def _bracket(B, o, zu, zv, za):
    """The bracket of single_run.advance at the node whose rows start at ``o``."""
    L = LANES
    return bracket(
        zu, load(B, o + NODE.u * L), zv, load(B, o + NODE.v * L), za, load(B, o + NODE.a * L)
    )


@njit(inline="always")
def _forced(r, B, o, p2_w, g_w):
    """Row r of the node at ``o`` plus its support forcing (hht.add_forcing)."""
    return add_forcing(r, load(B, o + NODE.fa * LANES), p2_w, load(B, o + NODE.fb * LANES), g_w)


@njit(inline="always")
def _factor(B, o, c):
    """The UL factor ul[c, i] of the node at ``o``, on all lanes."""
    return load(B, o + (NODE.f0 + c) * LANES)


@njit(inline="always")
def _update(B, o, z, cfc, dt, c1, c2, bdt2, gdt, keep):
    """The new acceleration and the Newmark updates of the node at ``o`` (single_run.advance),
    except on the lanes that ``keep`` their start state for the fix-up pass."""
    L = LANES
    a = load(B, o + NODE.a * L)
    an = new_acceleration(z, cfc, load(B, o + NODE.w * L))
    v = load(B, o + NODE.v * L)
    u = load(B, o + NODE.u * L)
    store(B, o + NODE.u * L, kept(keep, u, newmark_u(u, dt, v, c1, a, bdt2, an)))
    store(B, o + NODE.v * L, kept(keep, v, newmark_v(v, c2, a, gdt, an)))
    store(B, o + NODE.a * L, kept(keep, a, an))


@njit(nogil=True, cache=True, error_model="numpy", _nrt=REFCOUNTS)
def step(B, M, staggered, f_lo, tangents, rail_terms):
    """One HHT step of every lane (single_run.advance, operation for operation): the drive phase
    advanced by its rotation, then :func:`_rest_of_step`. ``tangents``: True where some lanes
    carry tangent vectors of others (``contacts.tangent_contacts``), None where none do (a
    version of its own, as fast as the step without tangents). ``rail_terms``: True where some
    lane has a rail term (F_r, c_r, k_r or c_s: numerics §14), None where none has: a version
    without the rail's rows and selects, bitwise the same at those terms' 0."""
    cs0, sn0 = _row(B, ROW.cos), _row(B, ROW.sin)
    _set_row(B, ROW.cos0, cs0)
    _set_row(B, ROW.sin0, sn0)
    cs, sn = rotate_phase(cs0, sn0, _row(B, ROW.cos_dt), _row(B, ROW.sin_dt))
    _set_row(B, ROW.cos, cs)
    _set_row(B, ROW.sin, sn)
    _rest_of_step(B, M, staggered, f_lo, cs, sn, tangents, rail_terms)


@njit(nogil=True, cache=True)
def _follow_candidates(B):
    """Row ``candidate`` of each tangent lane set to its base lane's: a tangent vector is
    redone with the split step of the point it belongs to (block_events.redo_events)."""
    for l in range(LANES):
        if lane(B, ROW.tangent, l) != 0.0:
            set_lane(B, ROW.candidate, l, lane(B, ROW.candidate, int(lane(B, ROW.follow, l))))


@njit(nogil=True, cache=True, error_model="numpy", _nrt=REFCOUNTS)
def last_step(B, M, staggered, f_lo, n_lane, steps, tangents, rail_terms):
    """:func:`step` as the last of a block of ``steps`` (batch.run_chunk_batched): the lanes
    whose count ``n_lane`` + ``steps`` reaches a multiple of PHASE_RESYNC take the exact
    drive phase instead of the rotation (no other step of a block can). A function of its
    own, so that the plain step is not slowed by merging the two phases lane by lane."""
    cs0, sn0 = _row(B, ROW.cos), _row(B, ROW.sin)
    _set_row(B, ROW.cos0, cs0)
    _set_row(B, ROW.sin0, sn0)
    cs, sn = rotate_phase(cs0, sn0, _row(B, ROW.cos_dt), _row(B, ROW.sin_dt))
    _set_row(B, ROW.cos, cs)
    _set_row(B, ROW.sin, sn)
    for l in range(LANES):
        n = n_lane[l] + steps
        if hht.resyncs(n):
            c, s = hht.exact_phase(lane(B, ROW.omega, l), n, lane(B, ROW.dt, l))
            set_lane(B, ROW.cos, l, c)
            set_lane(B, ROW.sin, l, s)
    cs, sn = _row(B, ROW.cos), _row(B, ROW.sin)
    _rest_of_step(B, M, staggered, f_lo, cs, sn, tangents, rail_terms)


@njit(nogil=True, cache=True, error_model="numpy", _nrt=REFCOUNTS)
def _rest_of_step(B, M, staggered, f_lo, cs, sn, tangents, rail_terms):
    """The step after its drive phase (``cs``, ``sn`` of every lane, in their rows too;
    at its start in rows cos0, sin0 for the fix-up pass)."""
    # The one function over 80 lines, and on purpose: its two passes over
    # the nodes carry y_{i+1}, y_{i+2} and the tip's terms as 8-tuples in vector registers
    # from one node to the next; cut into functions, the tuples would cross calls through
    # memory, or Numba's inliner (which these pieces already strain) would have to undo
    # the cut. It reads in order beside numerics §4–5 and
    # single_run.advance's loop body.
    align_frame()  # aligned spills (lanes.align_frame)
    L = LANES
    S_ = NV * L
    NB = N_HEADER * L
    g_old, p2_old = _row(B, ROW.g_old), _row(B, ROW.p2_old)
    _set_row(B, ROW.g_prev, g_old)  # what the fix-up pass needs, through memory
    _set_row(B, ROW.p2_prev, p2_old)
    _, _, phi_dd, g_new, g_w, p2_w = drive(
        _row(B, ROW.E),
        _row(B, ROW.omega),
        _row(B, ROW.a2),
        _row(B, ROW.dbar),
        _row(B, ROW.opa),
        _row(B, ROW.alpha),
        cs,
        sn,
        g_old,
        p2_old,
    )
    # the old values are read: this step's become the next step's old ones at once (kept in
    # registers across the node passes they would crowd the banded solve's)
    _set_row(B, ROW.g_old, g_new)
    _set_row(B, ROW.p2_old, phi_dd)

    # r = ℍ·bracket + forcing (single_run.advance), and at once the first sweep of ẑ = S⁻¹r
    # (banded.ul_solve), clamp to tip: row i needs the brackets of nodes i−2 … i+2 and
    # y_{i+1}, y_{i+2}, all carried in registers; only y is stored. (single_run.advance calls
    # h_matvec with scale 1.0: an exact multiply, left out here.)
    zu, zv, za = _row(B, ROW.zu), _row(B, ROW.zv), _row(B, ROW.za)
    z4 = _bracket(B, NB + (M - 1) * S_, zu, zv, za)  # z4 … z0: nodes i+2 … i−2
    z3 = _bracket(B, NB + (M - 2) * S_, zu, zv, za)
    z2 = _bracket(B, NB + (M - 3) * S_, zu, zv, za)
    z1 = _bracket(B, NB + (M - 4) * S_, zu, zv, za)
    o = NB + (M - 1) * S_  # row M−1, then M−2 (f_lo ≤ M−2: both carry the forcing)
    r = _forced(row_last(z2, z3, z4), B, o, p2_w, g_w)
    y4 = r
    store(B, o + NODE.y * L, y4)
    o -= S_
    r = _forced(row_clamp(z1, z2, z3, z4), B, o, p2_w, g_w)
    y3 = sweep_row_end(r, _factor(B, o, 1), y4)
    store(B, o + NODE.y * L, y3)
    for j in range(M - 4):  # rows i = M−3 … 2
        i = M - 3 - j
        o = NB + i * S_
        z0 = _bracket(B, o - 2 * S_, zu, zv, za)
        r = row_interior(z0, z1, z2, z3, z4)
        if i >= f_lo:
            r = _forced(r, B, o, p2_w, g_w)
        y2 = sweep_row(r, _factor(B, o, 0), y4, _factor(B, o, 1), y3)
        store(B, o + NODE.y * L, y2)
        z4, z3, z2, z1 = z3, z2, z1, z0
        y4, y3 = y3, y2
    # rows 1 and 0: z1 … z4 now hold the brackets of nodes 0 … 3, y3 and y4 rows 2, 3
    o = NB + S_
    r = row_free1(z1, z2, z3, z4)
    if f_lo <= 1:
        r = _forced(r, B, o, p2_w, g_w)
    y2 = sweep_row(r, _factor(B, o, 0), y4, _factor(B, o, 1), y3)
    store(B, o + NODE.y * L, y2)
    o = NB
    r = row_free0(z1, z2, z3)
    if f_lo <= 0:
        r = _forced(r, B, o, p2_w, g_w)
    if not staggered:
        r = plus(r, contact_row(_row(B, ROW.alpha), _row(B, ROW.two_h), _row(B, ROW.fc)))
    y1 = sweep_row(r, _factor(B, o, 0), y3, _factor(B, o, 1), y2)
    # the second sweep starts at the tip: ẑ₀ first, for the contact
    x0 = back_row_tip(y1, _factor(B, o, 2))

    # contact: the gap predictor and the branch-free solve of hht
    u0_pred = tip_predictor(
        load(B, NB + NODE.u * L),
        load(B, NB + NODE.v * L),
        load(B, NB + NODE.a * L),
        x0,
        _row(B, ROW.dt),
        _row(B, ROW.c1),
        _row(B, ROW.bdt2),
    )
    if staggered:
        p = gap_staggered(u0_pred, _row(B, ROW.x))
        pv = ZEROS
        s, fc_new = elastic_contact(
            p, _row(B, ROW.q), _row(B, ROW.inv_q_kappa), _row(B, ROW.g1), _row(B, ROW.g2)
        )
    else:
        p, pv, s, fc_new = lane_contact(B, u0_pred, x0, rail_terms)
    # tangent lanes take their base lane's branch (hht.tangent_step); ``tangents`` is None
    # without them, and Numba then compiles the step without this branch at all
    if tangents is not None:
        put_contact(B, p, pv, u0_pred, s, fc_new)
        tangent_contacts(B)
        s, fc_new = _row(B, ROW.gap), _row(B, ROW.fc_new)
    _set_row(B, ROW.bad, still_bad(_row(B, ROW.bad), s))
    _set_row(B, ROW.fc_new, fc_new)  # through memory, as the ones above
    # a lane whose gap crosses a stop this step keeps its start state (the vector step below
    # runs for all, its results dropped there), and the fix-up pass redoes it as
    # split.split_step (numerics §11); so do the tangent lanes that follow it
    s0 = minus(load(B, NB + NODE.u * L), _row(B, ROW.x))
    keep = event_candidate(
        _row(B, ROW.split), _row(B, ROW.tangent), s0, p, _row(B, ROW.fc), fc_new,
        _row(B, ROW.g1), _row(B, ROW.g2),
    )  # fmt: skip
    _set_row(B, ROW.candidate, keep)
    if _any(keep):
        _set_row(B, ROW.p, p)
        if tangents is not None:
            _follow_candidates(B)
        _second_pass(B, M, staggered, x0, _row(B, ROW.candidate), rail_terms)
    else:
        # the same pass, keeping nothing: LLVM folds its selects away, and this copy, the one
        # nearly every step takes, holds no mask in registers (holding one spilled the
        # sweep's eight-lane values to the stack and cost a third of the kernel's speed)
        _second_pass(B, M, staggered, x0, KEEP_NONE, rail_terms)


@njit(inline="always")
def _second_pass(B, M, staggered, x0, keep, rail_terms):
    """The step after its contact solve (``x0``: the tip's ẑ₀): the second sweep, the
    slider and the statistics; the lanes flagged in ``keep`` keep their start state for
    the fix-up pass (``events.kept``)."""
    L = LANES
    S_ = NV * L
    NB = N_HEADER * L
    # beam: the rest of the second sweep, tip to clamp, and with each ẑ_i at once
    # a_{n+1} = ẑ − cf·fc·w and the Newmark updates of node i (single_run.advance)
    cfc = contact_factor(_row(B, ROW.cf), _row(B, ROW.fc_new))
    k_dt, k_c1, k_c2 = _row(B, ROW.dt), _row(B, ROW.c1), _row(B, ROW.c2)
    k_bdt2, k_gdt = _row(B, ROW.bdt2), _row(B, ROW.gdt)
    tip_v_old = load(B, NB + NODE.v * L)  # the approach velocity of an onset (hht.accumulate)
    _update(B, NB, x0, cfc, k_dt, k_c1, k_c2, k_bdt2, k_gdt, keep)
    o = NB + S_
    x1 = back_row_next(load(B, o + NODE.y * L), _factor(B, o, 2), _factor(B, o, 3), x0)
    _update(B, o, x1, cfc, k_dt, k_c1, k_c2, k_bdt2, k_gdt, keep)
    for i in range(2, M):
        o = NB + i * S_
        x2 = back_row(
            load(B, o + NODE.y * L), _factor(B, o, 2), _factor(B, o, 4), x0, _factor(B, o, 3), x1
        )
        _update(B, o, x2, cfc, k_dt, k_c1, k_c2, k_bdt2, k_gdt, keep)
        x0, x1 = x1, x2

    # slider (single_run.advance)
    fc_new, fc = _row(B, ROW.fc_new), _row(B, ROW.fc)
    x_v_old = _row(B, ROW.xd)
    if staggered:
        x, xd, xa, xprev = slider_staggered(
            _row(B, ROW.x), _row(B, ROW.xprev), fc_new, _row(B, ROW.inv_m), k_dt
        )
        _set_row(B, ROW.xprev, xprev)
    elif rail_terms is None:
        x, xd, xa = slider_paper(
            _row(B, ROW.x), x_v_old, _row(B, ROW.xa), fc_new, fc, k_dt, k_c1, k_c2, k_bdt2,
            k_gdt, _row(B, ROW.opa), _row(B, ROW.inv_m), _row(B, ROW.alpha_m),
        )  # fmt: skip
    else:
        x, xd, xa = slider_monolithic(
            _row(B, ROW.x), x_v_old, _row(B, ROW.xa), fc_new, fc, k_dt, k_c1, k_c2, k_bdt2,
            k_gdt, _row(B, ROW.opa), _row(B, ROW.inv_m), _row(B, ROW.alpha_m), _row(B, ROW.rail),
        )  # fmt: skip
        if _any(_row(B, ROW.F_r)):  # the friction's impulse, or the slider held
            x, xd = plus(x, _row(B, ROW.d_x)), plus(xd, _row(B, ROW.d_v))
            x, xd, xa = stuck(_row(B, ROW.stick), _row(B, ROW.x_stick), x, xd, xa)
    _set_row(B, ROW.x, kept(keep, _row(B, ROW.x), x))
    _set_row(B, ROW.xd, kept(keep, x_v_old, xd))
    _set_row(B, ROW.xa, kept(keep, _row(B, ROW.xa), xa))

    # statistics (hht.accumulate), then this step's values become the old ones
    T = FIRST_STATS
    stats = accumulate(
        _row(B, T),
        _row(B, T + 1),
        _row(B, T + 2),
        _row(B, T + 3),
        _row(B, T + 4),
        _row(B, T + 5),
        _row(B, T + 6),
        _row(B, T + 7),
        _row(B, T + 8),
        _row(B, T + 9),
        _row(B, T + 10),
        _row(B, T + 11),
        load(B, NB + NODE.u * L),
        x,
        fc_new,
        fc,
        tip_v_old,
        x_v_old,
    )
    for j in range(ROW.stick_steps - T):  # the fields accumulate keeps, Stats' first ones
        _set_row(B, T + j, kept(keep, _row(B, T + j), stats[j]))
    if rail_terms is not None:  # steps ending stuck (hht.stuck_step; 0 without friction)
        J = ROW.stick_steps
        held_steps = plus(_row(B, J), stuck_step(_row(B, ROW.F_r), xd, xa))
        _set_row(B, J, kept(keep, _row(B, J), held_steps))
    _set_row(B, ROW.fc, kept(keep, fc, fc_new))
