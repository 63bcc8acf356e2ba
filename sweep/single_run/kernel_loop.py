"""One run's kernel loop (``sweep.simulate``): the HHT advance in slices, so that Ctrl-C is
seen promptly and the slices are bitwise one call; the impacts gathered as events; the
Lyapunov exponents from the tangents' sums; a kernel status turned into an exception or a
warning, and energies beyond float64 flagged."""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from kernels import EVENT_COLUMNS, Record, advance, no_events, status
from sweep.errors import SimulationError
from sweep.store import held_interrupts
from sweep.variables import COORDINATES, ENERGY_VARIABLES, LYAPUNOV_VARIABLES, declared


def raise_for_status(code: int, where: str, t: float) -> None:
    """Turn a kernel status into an exception (fatal) or a warning (flag); ``t`` is the
    time the run stopped at."""
    if code in status.FATAL:
        raise SimulationError(code, f"{where}: {status.explain(code, t)}")
    if code == status.DEEP_PENETRATION:
        warnings.warn(f"{where}: {status.explain(code, t)}", RuntimeWarning, stacklevel=3)


def energies_in_range(ds: xr.Dataset, code: int, where: str) -> int:
    """The energy terms are squares (½v², the elastic form, ½κδ², ½mẋ²) and their work
    integrals: with a finite state they can still overflow (E 1e155 without contact gave
    kinetic_energy inf with status ok). Such values become NaN and the status OUT_OF_RANGE,
    with a warning that names them; returns the status."""
    bad = [name for name in ENERGY_VARIABLES if not np.isfinite(ds[name].values).all()]
    if not bad or code in status.FATAL:
        return code
    for name in bad:
        ds[name].values[~np.isfinite(ds[name].values)] = np.nan
    warnings.warn(
        f"{where}: {', '.join(bad)} overflowed float64 and are NaN, status "
        f"{status.OUT_OF_RANGE} ({status.MEANINGS[status.OUT_OF_RANGE]}): the state stayed "
        "finite but these squares of it (beyond ~1e154) did not; the signals are kept. Lower E "
        "(or the initial state) so that the motion's squares fit in float64, or run without "
        "energy",
        RuntimeWarning,
        stacklevel=3,
    )
    return status.OUT_OF_RANGE


# Steps per kernel call (a few tens of milliseconds): Python sees Ctrl-C only between calls, since
# the
# kernel runs without the GIL. The state the kernel carries makes the slices bitwise one run.
SLICE_STEPS = 1 << 18


# An onset follows a free step, so a slice holds at most SLICE_STEPS/2 + 1 of them: a
# buffer of this many rows, emptied after each slice, never overflows
EVENT_ROWS = SLICE_STEPS // 2 + 2


EVENT_BYTES = 8 * len(EVENT_COLUMNS)


class ImpactLog:
    """The impact events of a run, gathered slice by slice from the kernel's buffer
    (``Record.events``), up to ``max_events`` of them (the rest are counted, not kept); with
    ``columns`` = STICK_COLUMNS, the slider's stick phases (``Record.sticks``), which open
    and close as contacts do (``record.stick_event``)."""

    def __init__(self, n_steps: int, max_events: int, columns: tuple = EVENT_COLUMNS):
        rows = min(EVENT_ROWS, n_steps // 2 + 2, max(max_events, 1))
        self.buffer = np.empty((rows, len(columns)))
        self.count = np.zeros(3, dtype=np.int64)
        self.parts: list[np.ndarray] = []
        self.kept = 0
        self.max_events = max_events
        self.full = False

    def rows(self) -> np.ndarray:
        """The buffer for the next slice: none once max_events are kept."""
        return self.buffer[:0] if self.full else self.buffer

    def collect(self) -> None:
        """Keep the events the slice closed; an open one moves to row 0 for the next."""
        closed = int(self.count[0])
        if closed:
            self.parts.append(self.buffer[:closed].copy())
            self.kept += closed
            if self.count[1]:
                self.buffer[0] = self.buffer[closed]
            self.count[0] = 0
        if self.kept + self.buffer.shape[0] > self.max_events and not self.full:
            self.full = True  # the next slice could pass the cap: stop recording
            if self.count[1]:  # the open event, as it stands
                self.parts.append(self.buffer[:1].copy())
                self.kept += 1
                self.count[1] = 0

    def events(self) -> np.ndarray:
        """(n, len(columns)): every kept event, an open one last (duration NaN)."""
        open_row = [self.buffer[:1].copy()] if self.count[1] and not self.full else []
        parts = self.parts + open_row
        return np.concatenate(parts) if parts else self.buffer[:0].copy()


def advance_in_slices(k, factors, state, n_steps, record, stats, tangents, logs=None):
    """``single_run.advance`` over ``n_steps`` in calls of at most SLICE_STEPS steps, bitwise the
    same as one call: each slice ends on a sample (or, for samples further apart than a
    slice, runs unrecorded up to the step before one); ``logs`` (ImpactLogs of the impacts
    and of the stick phases) gather the events. Returns (state, stats, status)."""
    every, samples, snaps = record.every, record.samples, record.snaps
    no_samples, no_snaps = samples[:0], snaps[:0]
    log, sticks = logs if logs is not None else (None, None)
    done = 0
    row = 0
    code = status.OK
    while done < n_steps:
        if every <= SLICE_STEPS:
            rows = min(SLICE_STEPS // every, (n_steps - done) // every)
            count, step_every = rows * every, every
        else:  # one sample: unrecorded slices, then the one that ends on it
            to_sample = every - done % every
            rows = 1 if to_sample <= SLICE_STEPS else 0
            count = to_sample if rows else min(SLICE_STEPS, to_sample - 1)
            step_every = count if rows else every
        recorded = samples[row : row + rows] if rows else no_samples
        snapped = snaps[row : row + rows] if rows and snaps.shape[0] else no_snaps
        events = list(no_events())
        if log is not None:
            events[:2] = log.rows(), log.count
        if sticks is not None:
            events[2:] = sticks.rows(), sticks.count
        part = Record(step_every, recorded, snapped, record.energy, *events)
        with held_interrupts():
            state, stats, code = advance(k, factors, state, count, part, stats, tangents)
        for each in (log, sticks):
            if each is not None:
                each.collect()
        done += count
        row += rows
        if code in status.FATAL:
            break
    return state, stats, code


def lyapunov_variables(tangents, t0: float, interval: float) -> dict:
    """``lyapunov(exponent)`` over the whole run and ``lyapunov_running(lyapunov_time,
    exponent)``, the estimate after each renormalisation, from ``tangents``' sums."""
    rows = int(tangents.written[0])
    k = tangents.sums.shape[0]
    times = interval * np.arange(1, rows + 1)
    running = tangents.history[:rows] / times[:, None] if rows else np.full((0, k), np.nan)
    final = running[-1] if rows else np.full(k, np.nan)
    exponent = declared(COORDINATES["exponent"], np.arange(1, k + 1))
    at = declared(COORDINATES["lyapunov_time"], t0 + times)
    return {
        "lyapunov": declared(LYAPUNOV_VARIABLES["lyapunov"], final).assign_coords(
            exponent=exponent
        ),
        "lyapunov_running": declared(LYAPUNOV_VARIABLES["lyapunov_running"], running).assign_coords(
            lyapunov_time=at, exponent=exponent
        ),
    }
