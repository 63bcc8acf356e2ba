"""A run's arguments checked and planned before anything is allocated (``simulate``): the
model, the step grid (whole steps between samples, numerics §4), the cost against the
limits, the step against the beam and the drive, the tangents' renormalisation and the
start."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from kernels import COLUMN, Numerics, contact_resolution
from sweep import params
from sweep.single_run.state import read_start
from sweep.spec import check_limits, check_offset, check_run, check_run_step


class RunArguments(NamedTuple):
    """``simulate``'s arguments beyond the model, as passed (before any is checked)."""

    M: object
    T: object
    dt: object
    alpha: object
    scheme: object
    forcing: object
    output_dt: object
    snapshots: object
    energy: object
    limits: object
    initial_state: object
    lyapunov_count: object


class Plan(NamedTuple):
    """A run's checked arguments and what follows from them (``plan_run``)."""

    model: dict  # the model parameters, validated
    M: int
    T: float
    requested_dt: float  # the dt asked for
    dt: float  # the step the run takes (params.run_grid)
    alpha: float
    scheme: str
    forcing: str
    numerics: Numerics
    bounds: dict  # the limits
    n_tangents: int
    columns: int  # of a sample row, with the snapshot's
    n_steps: int
    record_every: int
    interval: float  # output_dt as the run samples it
    n_rec: int
    renorm_every: int  # steps between the tangents' renormalisations
    start: object  # sweep.single_run.state.read_start's, or None: rest or first mode shape
    resolution: float  # Δt·√(κ(2/h + 1/m))
    snapshots: bool
    energy: bool


def plan_run(given: dict, run: RunArguments) -> Plan:
    """Check every argument of ``simulate`` (``given``: the model parameters; ``run``: the
    rest; ValueError, LimitError) and work out the run's step grid, renormalisation
    interval and start, before anything is allocated."""
    model = params.validate_model(given)
    M = params.check_M(run.M)
    T = params.check_real("T", run.T)
    dt = params.check_real("dt", run.dt)
    alpha = params.check_real("alpha", run.alpha)
    output_dt = params.check_real("output_dt", run.output_dt)
    scheme, forcing = run.scheme, run.forcing
    scheme_code = params.check_choice("scheme", scheme, params.SCHEMES)
    forcing_code = params.check_choice("forcing", forcing, params.FORCINGS)
    bounds = check_limits(run.limits)
    n_tangents = params.check_lyapunov_count(run.lyapunov_count, M, scheme)
    params.check_rail_scheme(model, scheme)
    # the cost first, in floating point: T/dt can exceed any integer the kernel counts in;
    # the work is nodes × steps (× lanes), so M = 1e6 is refused, not run for an hour
    columns = len(COLUMN) + (M + 1 if run.snapshots else 0)
    samples_estimate = max(T / output_dt, 1.0) + 1
    check_run(
        T / dt, samples_estimate, columns, M, bounds, f"simulate(T={T!r}, dt={dt!r})",
        lanes=1 + n_tangents,
    )  # fmt: skip
    # dt where T and output_dt are multiples of it; else the largest step <= dt that gives
    # whole steps between samples up to T (as a sweep point's time step)
    step, n_steps, record_every, interval = params.run_grid(T, dt, output_dt)
    # a step the beam or the drive cannot follow, or an offset float64 cannot resolve,
    # would run to the end with status ok and wrong numbers (sweep.spec.stability)
    check_run_step(model["omega"], model["a2"], dt, step)
    check_offset(
        model["x0"], model["u0"], model["g1"], model["g2"], model["E"], n_steps, "simulate: "
    )
    # once a drive period; a period longer than the run is never reached (and past 2**63
    # steps, at ω 1e-14 or T 1e-300, it would not fit the kernel's int64)
    renorm_every = max(1, min(round(2 * np.pi / model["omega"] / step), n_steps + 1))
    start = None
    if run.initial_state is not None:
        drive = {"omega": model["omega"], "E": model["E"], "dt": step, "forcing": forcing}
        start = read_start(run.initial_state, M, drive)
    return Plan(
        model=model, M=M, T=T, requested_dt=dt, dt=step, alpha=alpha, scheme=scheme,
        forcing=forcing, numerics=Numerics(M, step, alpha, scheme_code, forcing_code),
        bounds=bounds, n_tangents=n_tangents, columns=columns, n_steps=n_steps,
        record_every=record_every, interval=interval, n_rec=n_steps // record_every,
        renorm_every=renorm_every, start=start,
        resolution=contact_resolution(model["kappa"], model["m"], M, step),
        snapshots=run.snapshots, energy=run.energy,
    )  # fmt: skip
