"""One sweep point's schedule (numerics §10): the decisions both chunk kernels take alike,
then how a lane of the batched kernel's pool runs them.

- its start: the state its line's previous point left, when that point ran to its end
  (:func:`carries`), else a given state (``containers.Starts``), else its own initial one;
- its transient, in blocks of ``transient_periods`` drive periods (:func:`first_block`), each
  ended by the steady-state test on the block's stroboscopic samples (:func:`block_steady`),
  until the test passes or ``max_transient_periods`` are used (:func:`next_block`);
- its recorded window of ``record_periods``, then its reductions (:func:`finish`);
- one test of a status that stops a point where it is (:func:`stopped`).

``chunk.run_chunk`` runs it for one point after the other with ``single_run.advance``; the
lane functions below (:func:`fill_lane`, :func:`end_block`, :func:`finish_lane`) run it in the
lanes of ``pool.run_pool``, between blocks of steps: the lane filled with its point (from
rest, from a given state, or carrying the state its line's previous point left in the lane),
its blocks and window started and ended, its point finished. Only how each holds a point's
state (a ``State``, or rows of the eight-lane block) differs."""

from kernels import status
from kernels.containers import PARAM
from kernels.jit import njit
from kernels.point.summaries import finish_point, lyapunov_exponents, settled


@njit(nogil=True, cache=True)
def stopped(code):
    """True for a status that stopped the point's run where it was (status.STOPPED): no
    final state to carry, no exponents; the line's next point starts afresh."""
    return code in status.STOPPED


@njit(nogil=True, cache=True)
def carries(previous_point, previous_code):
    """True if a line's next point starts from the state its previous point left: there was
    one (``previous_point`` ≥ 0) and it ran to its end."""
    return previous_point >= 0 and not stopped(previous_code)


@njit(nogil=True, cache=True)
def next_block(config, used, steady):
    """Drive periods of the next transient block after ``used`` periods of transient, the
    last block ``steady`` or not; 0: the window now (steady, max_transient_periods used, or
    transient_periods 0)."""
    left = config.max_transient_periods - used
    if steady or left <= 0:
        return 0
    return min(config.transient_periods, left)


@njit(nogil=True, cache=True)
def first_block(config):
    """Drive periods of a point's first transient block: the next after none."""
    return next_block(config, 0, 0)


@njit(nogil=True, cache=True)
def block_steady(strobe, n_rows, point, stats, config):
    """1 if a transient block's stroboscopic rows (tip, tip velocity, gap: its start and the
    end of each period, ``n_rows`` of them) repeat (``summaries.settled``), on the scale of the
    tip's range over the block (``stats``), else 0."""
    tip_range = stats.tip_max - stats.tip_min
    omega = point[PARAM.omega]
    return (
        1 if settled(strobe, n_rows, omega, tip_range, config.period_max, config.steady_tol) else 0
    )


@njit(nogil=True, cache=True)
def finish(p, point, config, ends, stats, samples, exponents, out):
    """Point ``p``'s reductions into ``out`` (``summaries.finish_point``) and, when it ran to
    its end, its Lyapunov exponents from ``exponents`` = (the tangents' history, the rows
    written, steps per period); returns True if it did (its caller then writes the final
    state it holds)."""
    finish_point(p, point, config, ends, stats, samples, out)
    if stopped(ends.code):
        return False
    history, written, steps = exponents
    lyapunov_exponents(out, p, history, written, steps, ends.dt, out.periods[p])
    return True
