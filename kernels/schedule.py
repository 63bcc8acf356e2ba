"""One sweep point's schedule, the decisions both chunk kernels take alike (numerics §10):

- its start: the state its line's previous point left, when that point ran to its end
  (:func:`carries`), else a given state (``containers.Starts``), else its own initial one;
- its transient, in blocks of ``transient_periods`` drive periods (:func:`first_block`), each
  ended by the steady-state test on the block's stroboscopic samples (:func:`block_steady`),
  until the test passes or ``max_transient_periods`` are used (:func:`next_block`);
- its recorded window of ``record_periods``, then its reductions (:func:`finish`);
- one test of a status that stops a point where it is (:func:`stopped`).

``reduce.run_chunk`` runs it for one point after the other with ``single_run.advance``;
``lane_schedule`` runs it in the lanes of ``batch.run_pool``, between blocks of steps. Only
how each holds a point's state (a ``State``, or rows of the eight-lane block) differs."""

from numba import njit

from kernels import status
from kernels.containers import PARAM
from kernels.window import finish_point, lyapunov_exponents, settled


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
def first_block(config):
    """Drive periods of a point's first transient block; 0: no transient, the window now."""
    if config.transient_periods > 0 and config.max_transient_periods > 0:
        return min(config.transient_periods, config.max_transient_periods)
    return 0


@njit(nogil=True, cache=True)
def next_block(config, used, steady):
    """Drive periods of the next transient block after ``used`` periods of transient, the
    last block ``steady`` or not; 0: the window now (steady, or max_transient_periods used)."""
    left = config.max_transient_periods - used
    if steady or left <= 0:
        return 0
    return min(config.transient_periods, left)


@njit(nogil=True, cache=True)
def block_steady(strobe, n_rows, point, stats, config):
    """1 if a transient block's stroboscopic rows (tip, tip velocity, gap: its start and the
    end of each period, ``n_rows`` of them) repeat (``window.settled``), on the scale of the
    tip's range over the block (``stats``), else 0."""
    tip_range = stats.tip_max - stats.tip_min
    omega = point[PARAM.omega]
    return (
        1 if settled(strobe, n_rows, omega, tip_range, config.period_max, config.steady_tol) else 0
    )


@njit(nogil=True, cache=True)
def finish(p, point, config, ends, stats, samples, history, written, steps, out):
    """Point ``p``'s reductions into ``out`` (``window.finish_point``) and, when it ran to
    its end, its Lyapunov exponents from the tangents' ``history``; returns True if it did
    (its caller then writes the final state it holds)."""
    finish_point(p, point, config, ends, stats, samples, out)
    if stopped(ends.code):
        return False
    lyapunov_exponents(out, p, history, written, steps, ends.dt, out.periods[p])
    return True
