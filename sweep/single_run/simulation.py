"""One run of the model: validate, call the kernels once, return an xarray Dataset."""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from kernels import (
    COLUMN,
    RESOLVED_CONTACT,
    STICK_COLUMNS,
    Model,
    Record,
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
from sweep.single_run.kernel_loop import (
    EVENT_BYTES,
    ImpactLog,
    advance_in_slices,
    energies_in_range,
    lyapunov_variables,
    raise_for_status,
)
from sweep.single_run.plan import Plan, RunArguments, plan_run
from sweep.single_run.state import final_state, node_coordinate
from sweep.spec import run_memory
from sweep.store import call_text, held_interrupts, history_line, provenance, state_source
from sweep.variables import (
    LYAPUNOV_VARIABLES,
    RUN_SUMMARIES,
    declared,
    impact_variables,
    lyapunov_attributes,
    run_dataset,
    stick_fraction,
    stick_variables,
)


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
    (``sweep.store.lineage.state_source``)."""
    attrs = {name: float(ds[signal].values[0]) for name, signal in STARTED_AT.items()}
    return {**attrs, "initial_state": state_source(initial_state)}


def simulate(
    *,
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
    F_r: float = params.MODEL_DEFAULTS["F_r"],
    c_r: float = params.MODEL_DEFAULTS["c_r"],
    k_r: float = params.MODEL_DEFAULTS["k_r"],
    c_s: float = params.MODEL_DEFAULTS["c_s"],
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
    ``u0`` and tip velocity ``v0``, or from ``initial_state`` (``sweep.single_run.state``): the
    Dataset of an earlier run, which this run continues (bitwise: a run of T1 + T2 equals
    a run of T1 continued for T2) when ω, E and dt are the same, else restarts with the
    drive at phase 0; or one point of a sweep file, restarted at drive phase 0 as the
    sweep's continuation does (numerics §10). The Dataset is on ``time`` = t0, t0 + output_dt,
    …, t0 + T (t0 = 0 but for a continued run) and holds ``tip``, ``slider``,
    ``contact_force`` (the tip's force on the slider, numerics §1), ``support``, the energy
    terms of numerics §2 with the work of the support and of viscosity (with ``energy=True``:
    opt-in, since their per-step work integrals halve the run's speed), the
    beam shape ``beam(time, y)`` (if ``snapshots``), the impact statistics, every impact
    as an event on the ``impact`` dimension (``variables.run.IMPACT_VARIABLES``: onset time,
    stop, approach velocities, phase, duration, peak force; as many as ``max_memory``
    leaves room for, the rest counted with a warning) and the final state ``final_u(node)``,
    ``final_v``, … (``sweep.single_run.state``); parameters (the rail's F_r, c_r, k_r and
    the stops' c_s: numerics §14) and numerics are attributes (x0, xdot0, u0, v0 as an
    ``initial_state`` had them), ``history`` the call as made. ``lyapunov_count`` = k > 0
    carries k tangent vectors through the exact derivative of the step (numerics §9,
    monolithic scheme),
    renormalised once a drive period (the nearest whole number of steps), and adds the k
    largest Lyapunov exponents over the run, ``lyapunov(exponent)`` (per unit time), and their
    running estimate ``lyapunov_running(lyapunov_time, exponent)``, each with its tangents'
    norm, start and renormalisation as attributes (``variables.attributes.lyapunov_attributes``).
    Raises ``ValueError`` for bad input (a step the beam or the drive cannot follow, a
    slider offset float64 cannot resolve: ``sweep.spec.stability``), ``LimitError`` (a
    ValueError) for a run beyond ``limits`` (``max_steps_per_point``,
    ``max_node_steps_per_point``, ``max_memory`` of ``sweep.spec.limits``: checked before anything
    is allocated), ``SimulationError`` for a run the kernel stopped (non-finite state) or
    refused (staggered step beyond 2√(m/κ), numerics §5), and KeyboardInterrupt promptly on
    Ctrl-C (the kernel runs in slices of ``SLICE_STEPS``).
    """
    model = dict(
        omega=omega, E=E, m=m, kappa=kappa, d=d, g1=g1, g2=g2, x0=x0, xdot0=xdot0, a2=a2,
        u0=u0, v0=v0, F_r=F_r, c_r=c_r, k_r=k_r, c_s=c_s,
    )  # fmt: skip
    run = RunArguments(
        M=M, T=T, dt=dt, alpha=alpha, scheme=scheme, forcing=forcing, output_dt=output_dt,
        snapshots=snapshots, energy=energy, limits=limits, initial_state=initial_state,
        lyapunov_count=lyapunov_count,
    )  # fmt: skip
    return _simulated(model, run)


def _simulated(model: dict, run: RunArguments) -> xr.Dataset:
    """The run ``simulate`` was asked for: ``model``, its model parameters by name, and
    ``run``, its other arguments, as passed."""
    plan = plan_run(model, run)
    _warn_if_under_resolved(plan.resolution)
    k, factors, state, stats = _prepared(plan)
    n_first = state.n
    samples, snaps, record, log, tangents = _buffers(plan, k, factors, state)
    state, stats, code = advance_in_slices(
        k, factors, state, plan.n_steps, record, stats, tangents, log
    )
    omega, E = model["omega"], model["E"]
    where = (
        f"simulate(omega={omega!r}, m={model['m']!r}, kappa={model['kappa']!r}, d={model['d']!r})"
    )
    raise_for_status(code, where, state.n * plan.dt)
    ds, events = _dataset(plan, samples, snaps, state, stats, log, tangents, n_first)
    _warn_if_events_dropped(events.shape[0], stats.impacts, plan.bounds)
    if run.energy:
        code = energies_in_range(ds, code, f"simulate(omega={omega!r}, E={E!r})")
    _attributes(ds, plan, model, run, code)
    return ds


def _warn_if_under_resolved(resolution: float) -> None:
    if resolution > RESOLVED_CONTACT:
        warnings.warn(
            f"contact is under-resolved: dt*sqrt(kappa*(2/h + 1/m)) = {resolution:.3g} > "
            f"{RESOLVED_CONTACT:g} (numerics §8); impacts are inaccurate (the error grows as "
            "its square) and far beyond it can gain energy; lower dt",
            RuntimeWarning,
            stacklevel=4,  # simulate's caller (through _simulated)
        )


def _warn_if_events_dropped(kept: int, impacts: float, bounds: dict) -> None:
    if kept < impacts:
        warnings.warn(
            f"{int(impacts - kept)} of {int(impacts)} impacts were not kept as events: "
            f"max_memory = {bounds['max_memory']:.3g} bytes holds {kept} (n_impacts counts "
            "them all); raise limits={'max_memory': …}",
            RuntimeWarning,
            stacklevel=4,  # simulate's caller (through _simulated)
        )


def _prepared(plan: Plan):
    """(constants, factors, state, stats) of the run: at rest, in the first mode shape, or
    from its start (continued, or restarted at drive phase 0)."""
    start = plan.start
    with held_interrupts():  # prepare and new_stats hand NamedTuples back too
        k, factors, state = prepare(Model(**plan.model), plan.numerics)
        stats = new_stats()
        if start is not None and start.clock is not None:
            n0, cs, sn, xprev, work, loss = start.clock
            beam, slider = (start.u, start.v, start.a), (start.x, start.xd, start.xa, start.fc)
            state = resume(k, state, beam, slider, (n0, xprev, cs, sn, work, loss))
        elif start is not None:
            beam, slider = (start.u, start.v, start.a), (start.x, start.xd, start.xa, start.fc)
            state = restart(k, state, beam, slider)
    return k, factors, state, stats


def _buffers(plan: Plan, k, factors, state):
    """The run's sample rows (the first, its start, filled), snapshots, Record, impact log
    and tangents."""
    M, n_rec = plan.M, plan.n_rec
    samples = np.empty((n_rec + 1, len(COLUMN)))
    snaps = np.empty((n_rec + 1, M + 1)) if plan.snapshots else np.empty((0, M + 1))
    first_snap = snaps[0] if plan.snapshots else np.empty(0)
    sample(k, factors, state, plan.energy, samples[0], first_snap, (np.empty(M), np.empty(M)))
    record = Record(plan.record_every, samples[1:], snaps[1:], plan.energy, *no_events())
    # the events may take what the limit leaves beside the samples (check_run counted those)
    room = plan.bounds["max_memory"] - run_memory(n_rec + 1, plan.columns, M)
    # and the stick phases (F_r > 0) half of it, as rows of as many bytes at most
    share = 0.5 if plan.model["F_r"] > 0.0 else 1.0
    rows = int(min(max(room, 0.0) * share / EVENT_BYTES, 2**62))
    log = (ImpactLog(plan.n_steps, rows), ImpactLog(plan.n_steps, rows, STICK_COLUMNS))
    with held_interrupts():
        tangents = new_tangents(
            plan.n_tangents, M, plan.renorm_every, plan.n_steps // plan.renorm_every,
            plan.model["a2"],
        )  # fmt: skip
    tangents.counting[0] = 1
    return samples, snaps, record, log, tangents


def _dataset(plan: Plan, samples, snaps, state, stats, log, tangents, n_first: int):
    """(Dataset of the run's signals, summaries, final state, impacts and exponents, the
    impact events kept)."""
    dt, M = plan.dt, plan.M
    if n_first % plan.record_every == 0:  # on the output grid of the run it continues
        time = (n_first // plan.record_every + np.arange(plan.n_rec + 1)) * plan.interval
    else:
        time = n_first * dt + np.arange(plan.n_rec + 1) * plan.interval
    ds = run_dataset(samples, time, snaps if plan.snapshots else None, plan.energy)
    summaries = {
        "n_impacts": stats.impacts,
        "contact_fraction": stats.contact_steps / max(stats.steps, 1.0),
        "max_penetration": max_penetration(stats, plan.model["kappa"]),
        "max_contact_force": max_contact_force(stats),
    }
    extra = {name: declared(RUN_SUMMARIES[name], value) for name, value in summaries.items()}
    extra.update(final_state(state, M, dt))
    events, sticks = log[0].events(), log[1].events()
    extra.update(impact_variables(events, plan.model["omega"]))
    extra.update(stick_variables(sticks))
    t0 = n_first * dt
    held = stick_fraction(sticks, t0, t0 + plan.n_steps * dt)
    extra["stick_fraction"] = declared(RUN_SUMMARIES["stick_fraction"], held)
    if plan.n_tangents:
        renorm = plan.renorm_every
        extra.update(lyapunov_variables(tangents, n_first * dt, renorm * dt))
        method = lyapunov_attributes(
            {
                "renormalisation_interval": renorm * dt,
                "renormalisation_steps": renorm,
                "reference_frequency": reference_frequency(plan.model["a2"]),
                "start_time": n_first * dt,
            }
        )
        for name in LYAPUNOV_VARIABLES:
            extra[name].attrs.update(method)
    # one Dataset built at once: each assign would align every variable again (ms a call)
    coords = {**ds.coords, "node": node_coordinate(M)}
    return xr.Dataset({**ds.data_vars, **extra}, coords=coords), events


def _attributes(ds: xr.Dataset, plan: Plan, given: dict, run: RunArguments, code: int) -> None:
    """The run's attributes: provenance, the call as made (``given`` model parameters and
    ``run``'s arguments, in the signature's order), the model (as the start had it), the
    numerics and the status."""
    start, initial_state = plan.start, run.initial_state
    ds.attrs.update(provenance())
    call = {**given, **run._asdict()}
    if start is not None:  # a Dataset's repr is pages long: where it comes from instead
        call["initial_state"] = Described(f"<Dataset: {state_source(initial_state)}>")
    ds.attrs["history"] = history_line(None, call_text("sweep.simulate", call))
    ds.attrs.update(plan.model)
    if start is not None:  # the start it took, not the x0, xdot0, u0, v0 it did not use
        ds.attrs.update(started_from(ds, initial_state))
    if start is None:
        began = "rest" if given["u0"] == 0 and given["v0"] == 0 else "first mode shape"
    else:
        began = "continued" if start.clock is not None else "restarted at drive phase 0"
    ds.attrs.update(
        M=plan.M,
        T=plan.T,
        dt=plan.requested_dt,
        time_step=plan.dt,
        alpha=plan.alpha,
        scheme=plan.scheme,
        forcing=plan.forcing,
        output_dt=plan.interval,
        steps=plan.n_steps,
        contact_resolution=plan.resolution,
        status=code,
        status_meaning=status.MEANINGS[code],
        start=began,
    )
    ds.attrs["title"] = "beam with a slider: one run (Dumont, Kuttler, Shillor 2003)"
