"""One run of the model: validate, call the kernels once, return an xarray Dataset."""

from __future__ import annotations

import signal
import threading
import warnings
from contextlib import contextmanager

import numpy as np
import xarray as xr

from kernels import (
    COLUMN,
    EVENT_COLUMNS,
    RESOLVED_CONTACT,
    Model,
    Numerics,
    Record,
    advance,
    contact_resolution,
    max_contact_force,
    max_penetration,
    new_stats,
    new_tangents,
    no_events,
    prepare,
    reference_frequency,
    restart,
    resume,
    sample,
    status,
)
from sweep import params
from sweep.attributes import lyapunov_attributes, with_attrs
from sweep.io import call_text, history_line, provenance, state_source
from sweep.limits import check_limits, check_run, run_memory
from sweep.run_variables import (
    ENERGY_VARIABLES,
    LYAPUNOV_VARIABLES,
    RUN_SUMMARIES,
    impact_variables,
    run_dataset,
)
from sweep.stability import check_offset, check_run_step
from sweep.state import final_state, node_coordinate, read_start


class SimulationError(RuntimeError):
    """A run the kernel stopped or refused; ``status`` is the kernel's code."""

    def __init__(self, code: int, message: str):
        super().__init__(message)
        self.status = code


def raise_for_status(code: int, where: str, t: float) -> None:
    """Turn a kernel status into an exception (fatal) or a warning (flag); ``t`` is the
    time the run stopped at."""
    if code in status.FATAL:
        raise SimulationError(code, f"{where}: {status.explain(code, t)}")
    if code == status.DEEP_PENETRATION:
        warnings.warn(f"{where}: {status.explain(code, t)}", RuntimeWarning, stacklevel=3)


@contextmanager
def held_interrupts():
    """Hold a Ctrl-C that arrives during a kernel call until the call has returned.

    Numba hands a NamedTuple back to Python by calling its class, which runs Python code: a
    KeyboardInterrupt raised there, inside Numba's boxing, crashes the process. So, in the
    main thread, SIGINT's handler is swapped for one that only notes the signal, and the
    original handler (the default one raises KeyboardInterrupt) runs once the call is done.
    """
    previous = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or not callable(previous):
        yield  # no Python handler to defer (signals reach only the main thread)
        return
    caught = []
    signal.signal(signal.SIGINT, lambda signum, frame: caught.append(frame))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if caught:
            previous(signal.SIGINT, caught[0])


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


# Steps per kernel call (about 40 ms): Python sees Ctrl-C only between calls, since the
# kernel runs without the GIL. The state the kernel carries makes the slices bitwise one run.
SLICE_STEPS = 1 << 18
# An onset follows a free step, so a slice holds at most SLICE_STEPS/2 + 1 of them: a
# buffer of this many rows, emptied after each slice, never overflows
EVENT_ROWS = SLICE_STEPS // 2 + 2
EVENT_BYTES = 8 * len(EVENT_COLUMNS)


class ImpactLog:
    """The impact events of a run, gathered slice by slice from the kernel's buffer
    (``Record.events``), up to ``max_events`` of them (the rest are counted, not kept)."""

    def __init__(self, n_steps: int, max_events: int):
        rows = min(EVENT_ROWS, n_steps // 2 + 2, max(max_events, 1))
        self.buffer = np.empty((rows, len(EVENT_COLUMNS)))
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
        """(n, len(EVENT_COLUMNS)): every kept event, an open one last (duration NaN)."""
        open_row = [self.buffer[:1].copy()] if self.count[1] and not self.full else []
        parts = self.parts + open_row
        return np.concatenate(parts) if parts else np.empty((0, len(EVENT_COLUMNS)))


def advance_in_slices(k, factors, state, n_steps, record, stats, tangents, impacts=None):
    """``hht.advance`` over ``n_steps`` in calls of at most SLICE_STEPS steps, bitwise the
    same as one call: each slice ends on a sample (or, for samples further apart than a
    slice, runs unrecorded up to the step before one); ``impacts`` (an ImpactLog) gathers
    the impact events. Returns (state, stats, status)."""
    every, samples, snaps = record.every, record.samples, record.snaps
    no_samples, no_snaps = samples[:0], snaps[:0]
    log = impacts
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
        events, event_count = (log.rows(), log.count) if log is not None else no_events()
        part = Record(step_every, recorded, snapped, record.energy, events, event_count)
        with held_interrupts():
            state, stats, code = advance(k, factors, state, count, part, stats, tangents)
        if log is not None:
            log.collect()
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
    coords = {"exponent": np.arange(1, k + 1), "lyapunov_time": t0 + times}
    out = {
        "lyapunov": xr.DataArray(
            final, dims=("exponent",), coords={"exponent": coords["exponent"]}
        ),
        "lyapunov_running": xr.DataArray(
            running, dims=("lyapunov_time", "exponent"), coords=coords
        ),
    }
    for name, da in out.items():
        with_attrs(da, *LYAPUNOV_VARIABLES[name])
    with_attrs(out["lyapunov"]["exponent"], "1", "Lyapunov exponent, by decreasing value")
    with_attrs(out["lyapunov_running"]["lyapunov_time"], "1", "time of the renormalisation")
    return out


class Described(str):
    """A call argument shown in ``history`` by its description, unquoted."""

    def __repr__(self) -> str:
        return str(self)


# a run's first sample is its start: the attributes that name the start, from it
STARTED_AT = {"x0": "slider", "xdot0": "slider_velocity", "u0": "tip", "v0": "tip_velocity"}


def started_from(ds: xr.Dataset, initial_state: xr.Dataset) -> dict:
    """The attributes of a run from ``initial_state``: x0, xdot0 (the slider) and u0, v0
    (the tip) as that state had them, not the parameters the state replaced (they said
    x0 = 0 for a slider started at 0.0117), and ``initial_state``, where it came from
    (``sweep.io.state_source``)."""
    attrs = {name: float(ds[signal].values[0]) for name, signal in STARTED_AT.items()}
    return {**attrs, "initial_state": state_source(initial_state)}


def simulate(
    omega: float = params.MODEL_DEFAULTS["omega"],
    E: float = params.MODEL_DEFAULTS["E"],
    m: float = params.MODEL_DEFAULTS["m"],
    kappa: float = params.MODEL_DEFAULTS["kappa"],
    d: float = params.MODEL_DEFAULTS["d"],
    g1: float = params.MODEL_DEFAULTS["g1"],
    g2: float = params.MODEL_DEFAULTS["g2"],
    x0: float = params.MODEL_DEFAULTS["x0"],
    xdot0: float = params.MODEL_DEFAULTS["xdot0"],
    a2: float = params.MODEL_DEFAULTS["a2"],
    u0: float = params.MODEL_DEFAULTS["u0"],
    v0: float = params.MODEL_DEFAULTS["v0"],
    M: int = params.RUN_NUMERICS_DEFAULTS["M"],
    T: float = params.RUN_NUMERICS_DEFAULTS["T"],
    dt: float = params.RUN_NUMERICS_DEFAULTS["dt"],
    alpha: float = params.RUN_NUMERICS_DEFAULTS["alpha"],
    scheme: str = params.RUN_NUMERICS_DEFAULTS["scheme"],
    forcing: str = params.RUN_NUMERICS_DEFAULTS["forcing"],
    output_dt: float = params.RUN_NUMERICS_DEFAULTS["output_dt"],
    snapshots: bool = False,
    energy: bool = False,
    limits: dict | None = None,
    initial_state: xr.Dataset | None = None,
    lyapunov_count: int = 0,
) -> xr.Dataset:
    """Simulate the beam with a slider and return the recorded signals and its final state.

    The beam starts at rest, or in its first discrete mode shape with tip displacement
    ``u0`` and tip velocity ``v0``, or from ``initial_state`` (``sweep.state``): the
    Dataset of an earlier run, which this run continues (bitwise: a run of T1 + T2 equals
    a run of T1 continued for T2) when ω, E and dt are the same, else restarts with the
    drive at phase 0; or one point of a sweep file, restarted at drive phase 0 as the
    sweep's continuation does (numerics §10). The Dataset is on ``time`` = t0, t0 + output_dt,
    …, t0 + T (t0 = 0 but for a continued run) and holds ``tip``, ``slider``,
    ``contact_force`` (the tip's force on the slider, numerics §1), ``support``, the energy
    terms of numerics §2 with the work of the support and of viscosity (with ``energy=True``:
    opt-in, since their per-step work integrals halve the run's speed), the
    beam shape ``beam(time, y)`` (if ``snapshots``), the impact statistics, every impact
    as an event on the ``impact`` dimension (``run_variables.IMPACT_VARIABLES``: onset time,
    stop, approach velocities, phase, duration, peak force; as many as ``max_memory``
    leaves room for, the rest counted with a warning) and the final
    state ``final_u(node)``, ``final_v``, ``final_a``, ``final_x``, … (``sweep.state``);
    parameters and numerics are attributes (from ``initial_state``: x0, xdot0, u0, v0 as the
    state had them, and ``initial_state``, where it came from), ``history`` the call as
    made. ``lyapunov_count`` = k > 0 carries k tangent
    vectors through the exact derivative of the step (numerics §9, monolithic scheme),
    renormalised once a drive period (the nearest whole number of steps), and adds the k
    largest Lyapunov exponents over the run, ``lyapunov(exponent)`` (per unit time), and their
    running estimate ``lyapunov_running(lyapunov_time, exponent)``, each with its tangents'
    norm, start and renormalisation as attributes (``variables.lyapunov_attributes``).
    Raises ``ValueError``
    for bad input (a step the beam or the drive cannot follow, a slider offset float64
    cannot resolve: ``sweep.stability``), ``LimitError`` (a ValueError) for a run beyond
    ``limits`` (``max_steps_per_point``, ``max_node_steps_per_point``, ``max_memory`` of
    ``sweep.limits``: checked before anything is allocated), ``SimulationError`` for a run
    the kernel stopped (non-finite state) or refused (staggered step beyond 2√(m/κ), numerics
    §5), and KeyboardInterrupt promptly on Ctrl-C (the kernel runs in slices of
    ``SLICE_STEPS``).
    """
    call = dict(locals())  # the arguments as passed, for history (before any is checked)
    model = params.validate_model(
        dict(
            omega=omega, E=E, m=m, kappa=kappa, d=d, g1=g1, g2=g2, x0=x0, xdot0=xdot0, a2=a2,
            u0=u0, v0=v0,
        )
    )  # fmt: skip
    M = params.check_M(M)
    T = params.check_real("T", T)
    dt = params.check_real("dt", dt)
    alpha = params.check_real("alpha", alpha)
    output_dt = params.check_real("output_dt", output_dt)
    scheme_code = params.check_choice("scheme", scheme, params.SCHEMES)
    forcing_code = params.check_choice("forcing", forcing, params.FORCINGS)
    bounds = check_limits(limits)
    n_tangents = params.check_lyapunov_count(lyapunov_count, M, scheme)
    # the cost first, in floating point: T/dt can exceed any integer the kernel counts in;
    # the work is nodes × steps (× lanes), so M = 1e6 is refused, not run for an hour
    columns = len(COLUMN) + (M + 1 if snapshots else 0)
    samples_estimate = max(T / output_dt, 1.0) + 1
    check_run(
        T / dt, samples_estimate, columns, M, bounds, f"simulate(T={T!r}, dt={dt!r})",
        lanes=1 + n_tangents,
    )  # fmt: skip
    # dt where T and output_dt are multiples of it; else the largest step <= dt that gives
    # whole steps between samples up to T (as a sweep point's time step)
    step, n_steps, record_every, interval = params.run_grid(T, dt, output_dt)
    # a step the beam or the drive cannot follow, or an offset float64 cannot resolve,
    # would run to the end with status ok and wrong numbers (sweep.stability)
    check_run_step(model["omega"], model["a2"], dt, step)
    check_offset(
        model["x0"], model["u0"], model["g1"], model["g2"], model["E"], n_steps, "simulate: "
    )
    requested_dt, dt = dt, step  # from here on dt is the step the run takes
    n_rec = n_steps // record_every
    # once a drive period; a period longer than the run is never reached (and past 2**63
    # steps, at ω 1e-14 or T 1e-300, it would not fit the kernel's int64)
    renorm_every = max(1, min(round(2 * np.pi / model["omega"] / dt), n_steps + 1))
    start = None
    if initial_state is not None:
        drive = {"omega": model["omega"], "E": model["E"], "dt": dt, "forcing": forcing}
        start = read_start(initial_state, M, drive)
    resolution = contact_resolution(model["kappa"], model["m"], M, dt)
    if resolution > RESOLVED_CONTACT:
        warnings.warn(
            f"contact is under-resolved: dt*sqrt(kappa*(2/h + 1/m)) = {resolution:.3g} > "
            f"{RESOLVED_CONTACT:g} (numerics §8); impacts are inaccurate (the error grows as "
            "its square) and far beyond it can gain energy; lower dt",
            RuntimeWarning,
            stacklevel=2,
        )

    with held_interrupts():  # prepare and new_stats hand NamedTuples back too
        k, factors, state = prepare(
            Model(**model), Numerics(M, dt, alpha, scheme_code, forcing_code)
        )
        stats = new_stats()
        if start is not None and start.clock is not None:
            n0, cs, sn, xprev, work, loss = start.clock
            state = resume(
                k, state, start.u, start.v, start.a, n0, start.x, start.xd, start.xa,
                start.fc, xprev, cs, sn, work, loss,
            )  # fmt: skip
        elif start is not None:
            state = restart(
                k, state, start.u, start.v, start.a, start.x, start.xd, start.xa, start.fc
            )
    n_first = state.n
    samples = np.empty((n_rec + 1, len(COLUMN)))
    snaps = np.empty((n_rec + 1, M + 1)) if snapshots else np.empty((0, M + 1))
    first_snap = snaps[0] if snapshots else np.empty(0)
    sample(k, factors, state, energy, samples[0], first_snap, (np.empty(M), np.empty(M)))
    record = Record(record_every, samples[1:], snaps[1:], energy, *no_events())
    # the events may take what the limit leaves beside the samples (check_run counted those)
    room = bounds["max_memory"] - run_memory(n_rec + 1, columns, M)
    log = ImpactLog(n_steps, int(min(max(room, 0.0) / EVENT_BYTES, 2**62)))
    with held_interrupts():
        tangents = new_tangents(n_tangents, M, renorm_every, n_steps // renorm_every, model["a2"])
    tangents.counting[0] = 1
    state, stats, code = advance_in_slices(k, factors, state, n_steps, record, stats, tangents, log)
    raise_for_status(
        code,
        f"simulate(omega={omega!r}, m={m!r}, kappa={kappa!r}, d={d!r})",
        state.n * dt,
    )

    if n_first % record_every == 0:  # on the output grid of the run it continues
        time = (n_first // record_every + np.arange(n_rec + 1)) * interval
    else:
        time = n_first * dt + np.arange(n_rec + 1) * interval
    ds = run_dataset(samples, time, snaps if snapshots else None, energy)
    summaries = {
        "n_impacts": stats.impacts,
        "contact_fraction": stats.contact_steps / max(stats.steps, 1.0),
        "max_penetration": max_penetration(stats, model["kappa"]),
        "max_contact_force": max_contact_force(stats),
    }
    extra = {
        name: ((), value, {"units": RUN_SUMMARIES[name][0], "long_name": RUN_SUMMARIES[name][1]})
        for name, value in summaries.items()
    }
    extra.update(final_state(state, M, dt))
    events = log.events()
    extra.update(impact_variables(events, model["omega"]))
    if events.shape[0] < stats.impacts:
        warnings.warn(
            f"{int(stats.impacts - events.shape[0])} of {int(stats.impacts)} impacts were not "
            f"kept as events: max_memory = {bounds['max_memory']:.3g} bytes holds "
            f"{events.shape[0]} (n_impacts counts them all); raise limits={{'max_memory': …}}",
            RuntimeWarning,
            stacklevel=2,
        )
    if n_tangents:
        extra.update(lyapunov_variables(tangents, n_first * dt, renorm_every * dt))
        method = lyapunov_attributes(
            {
                "renormalisation_interval": renorm_every * dt,
                "renormalisation_steps": renorm_every,
                "reference_frequency": reference_frequency(model["a2"]),
                "start_time": n_first * dt,
            }
        )
        for name in LYAPUNOV_VARIABLES:
            extra[name].attrs.update(method)
    # one Dataset built at once: each assign would align every variable again (ms a call)
    coords = {**ds.coords, "node": node_coordinate(M)}
    ds = xr.Dataset({**ds.data_vars, **extra}, coords=coords)
    if energy:
        code = energies_in_range(ds, code, f"simulate(omega={omega!r}, E={E!r})")
    ds.attrs.update(provenance())
    if start is not None:  # a Dataset's repr is pages long: where it comes from instead
        call["initial_state"] = Described(f"<Dataset: {state_source(initial_state)}>")
    ds.attrs["history"] = history_line(None, call_text("sweep.simulate", call))
    ds.attrs.update(model)
    if start is not None:  # the start it took, not the x0, xdot0, u0, v0 it did not use
        ds.attrs.update(started_from(ds, initial_state))
    ds.attrs.update(
        M=M,
        T=T,
        dt=requested_dt,
        time_step=dt,
        alpha=alpha,
        scheme=scheme,
        forcing=forcing,
        output_dt=interval,
        steps=n_steps,
        contact_resolution=resolution,
        status=code,
        status_meaning=status.MEANINGS[code],
        start="rest"
        if start is None and u0 == 0 and v0 == 0
        else (
            "first mode shape"
            if start is None
            else ("continued" if start.clock is not None else "restarted at drive phase 0")
        ),
    )
    ds.attrs["title"] = "beam with a slider: one run (Dumont, Kuttler, Shillor 2003)"
    return ds
