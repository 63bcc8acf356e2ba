"""States in and out: a run's final state as Dataset variables, and a state to start from.

The state of the monolithic step is z = (u, v, a, x, ẋ, ẍ, fc), 3M + 4 numbers (numerics §9).
``simulate`` returns it as the ``final_*`` variables of its Dataset, with what its clock and
drive need to go on (``final_step``, ``final_drive_cos``, …); every sweep file holds the
same ``final_*`` variables for each point, at drive phase 0 (its window ends on a whole
number of periods). ``simulate(initial_state=...)`` takes either:

- a run's Dataset: with the same ω, E and Δt the run goes on from it, clock and drive
  included, bitwise the run it continues; otherwise the drive restarts at phase 0, at
  t = 0, which needs a state that ended on a whole number of drive periods;
- a sweep point (``maps.sel(omega=…, m=…, …)``, or ``sweep.point``): the drive restarts at
  phase 0, as the sweep's continuation does (numerics §10).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import xarray as xr

from sweep.variables import (
    CLOCK,
    CORE,
    FORCE,
    FROM_STATE,
    MAP_COORDINATES,
    MAP_VARIABLES,
    declared,
    entry,
)

# phase 0 within this many periods: a state "ended on a whole number of drive periods"
PHASE_TOL = 1e-9


@dataclass(frozen=True)
class Start:
    """A validated initial state: what the kernel's ``restart`` or ``resume`` takes."""

    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    x: float
    xd: float
    xa: float
    fc: float
    # None: the drive restarts at phase 0 (constants.restart); else the run goes on
    # (constants.resume) from (step, cos, sin, xprev, support_work, viscous_dissipation)
    clock: tuple | None = None
    time: float = 0.0


def final_state(state, M: int, dt: float) -> dict:
    """The ``final_*`` variables of a run's last ``kernels.containers.State``, as declared
    (a sweep point's maps, the run's clock), for a Dataset on a ``node`` coordinate
    (``node_coordinate``)."""
    out = {name: entry(MAP_VARIABLES[name], getattr(state, f)) for name, f in FROM_STATE.items()}
    clock = {
        "final_time": state.n * dt,
        "final_step": state.n,
        "final_drive_cos": state.cos,
        "final_drive_sin": state.sin,
        "final_xprev": state.xprev,
        "final_support_work": state.support_work,
        "final_viscous_dissipation": state.viscous_loss,
    }
    for name, value in clock.items():
        out[name] = entry(CLOCK[name], value)
    return out


def node_coordinate(M: int) -> xr.DataArray:
    """The ``node`` coordinate of a final state: y_i = i/M."""
    return declared(MAP_COORDINATES["node"], np.arange(M) / M)


def read_start(initial_state: object, M: int, run: dict) -> Start:
    """Check ``initial_state`` (a Dataset with the ``final_*`` variables) against a run of
    M unknowns and ``run`` = {omega, E, dt, forcing}; say how the run starts from it."""
    if not isinstance(initial_state, xr.Dataset):
        raise ValueError(
            "initial_state must be an xarray Dataset with the final_* variables of a run "
            "(sweep.simulate's result) or of one sweep point (maps.sel(...), sweep.point), "
            f"got {type(initial_state).__name__}"
        )
    ds = initial_state
    missing = [name for name in (*CORE, FORCE) if name not in ds]
    if missing:
        raise ValueError(
            f"initial_state lacks {missing}: pass a run's Dataset (sweep.simulate) or one point "
            "of a sweep file (maps.sel(omega=..., m=..., ...))"
        )
    start = _state_values(ds, M)
    if "final_step" not in ds:  # a sweep point: at drive phase 0 by construction
        return _restarted(start, run)
    return _continued_or_restarted(ds, start, run)


def _state_values(ds: xr.Dataset, M: int) -> Start:
    """The beam's three vectors and the slider's and contact's values of ``ds``, checked:
    one point's, M unknowns, all finite."""
    beam = []
    for name in CORE[:3]:
        values = _numbers(ds, name)
        if values.ndim != 1:
            raise ValueError(
                f"initial_state {name} must be one point's beam (dims node), got dims "
                f"{ds[name].dims}: select one point of the sweep first (.sel(omega=..., ...))"
            )
        if values.size != M:
            raise ValueError(
                f"initial_state has M = {values.size} beam unknowns ({name}), this run has "
                f"M = {M}: the state of another discretisation cannot be carried"
            )
        beam.append(values.copy())
    scalars = []
    for name in (*CORE[3:], FORCE):
        values = _numbers(ds, name)
        if values.size != 1:
            raise ValueError(
                f"initial_state {name} must be a single value, got shape {values.shape}: "
                "select one point of the sweep first"
            )
        scalars.append(float(values.reshape(())))
    bad = [n for n, v in zip(CORE, (*beam, *scalars), strict=False) if not np.isfinite(v).all()]
    if not math.isfinite(scalars[-1]):
        bad.append(FORCE)
    if bad:
        raise ValueError(
            f"initial_state has non-finite values in {bad}: the point it comes from failed "
            "(see its status); start from another state"
        )
    return Start(*beam, *scalars)


def _continued_or_restarted(ds: xr.Dataset, start: Start, run: dict) -> Start:
    """A run's state with its clock: continued where ω, E, dt and the forcing are the run's,
    else restarted at drive phase 0 (only from a state that ended on a whole period)."""
    _check_clock(ds)
    # the step the state's run took ("time_step"; "dt" in files written before it)
    state_run = {
        "omega": _attr(ds, "omega"),
        "E": _attr(ds, "E"),
        "dt": _attr(ds, "time_step") if _attr(ds, "time_step") is not None else _attr(ds, "dt"),
    }
    same = all(
        state_run[name] is not None and float(state_run[name]) == float(run[name])
        for name in ("omega", "E", "dt")
    )
    if same and ds.attrs.get("forcing", run["forcing"]) == run["forcing"]:
        clock = tuple(
            (int if name == "final_step" else float)(np.asarray(ds[name].values).reshape(()))
            for name in (
                "final_step",
                "final_drive_cos",
                "final_drive_sin",
                "final_xprev",
                "final_support_work",
                "final_viscous_dissipation",
            )
        )
        t0 = float(np.asarray(ds["final_time"].values).reshape(()))
        return replace(start, clock=clock, time=t0)
    omega_state = _attr(ds, "omega")
    t0 = float(np.asarray(ds["final_time"].values).reshape(()))
    if omega_state is None:
        raise ValueError(
            "initial_state has a clock (final_step) but no omega attribute: its drive phase is "
            "unknown; pass the Dataset sweep.simulate returned, with its attributes"
        )
    periods = t0 * float(omega_state) / (2 * math.pi)
    if abs(periods - round(periods)) > PHASE_TOL * max(1.0, periods):
        raise ValueError(
            f"initial_state ended at t = {t0!r}, {periods:.6f} drive periods of its omega = "
            f"{float(omega_state)!r}: a run with another omega, E or dt restarts the drive at "
            "phase 0, which needs a state that ended on a whole number of drive periods "
            "(run T = N*2*pi/omega with dt dividing the period)"
        )
    return _restarted(start, run)


def _numbers(ds: xr.Dataset, name: str) -> np.ndarray:
    """Variable ``name`` of an initial state as float64; ValueError naming it if it holds
    anything else (a string raised "could not convert string to float", unnamed)."""
    try:
        return np.asarray(ds[name].values, dtype=float)
    except (TypeError, ValueError):
        first = np.asarray(ds[name].values).ravel()[:1].tolist()
        raise ValueError(
            f"initial_state {name} must hold numbers, got {ds[name].dtype} values (e.g. "
            f"{first}): pass a run's Dataset (sweep.simulate) or one point of a sweep file"
        ) from None


def _check_clock(ds: xr.Dataset) -> None:
    """The clock variables of a run's state: present, single finite numbers, a whole
    final_step. A NaN there raised "cannot convert float NaN to integer", or ran into a
    non-finite state blamed on the drive."""
    missing = [name for name in CLOCK if name not in ds]
    if missing:
        raise ValueError(
            f"initial_state has final_step but lacks {missing}: pass the Dataset "
            "sweep.simulate returned, with all its final_* variables"
        )
    bad = []
    for name in CLOCK:
        values = _numbers(ds, name)
        if values.size != 1:
            raise ValueError(f"initial_state {name} must be a single value, got {values.shape}")
        if not math.isfinite(float(values.reshape(()))):
            bad.append(name)
    if bad:
        raise ValueError(
            f"initial_state has non-finite values in {bad}: its run's clock is lost; start "
            "from another state"
        )
    step = float(_numbers(ds, "final_step").reshape(()))
    if step != round(step) or step < 0:
        raise ValueError(f"initial_state final_step must be a whole count >= 0, got {step!r}")


def _restarted(start: Start, run: dict) -> Start:
    if run["forcing"] != "consistent":
        raise ValueError(
            "a state restarted at drive phase 0 needs forcing = 'consistent': the paper "
            "variant's transformed variable ū = u − ηφ ties the state to the drive (numerics §3), "
            f"got forcing = {run['forcing']!r}"
        )
    return start


def _attr(ds: xr.Dataset, name: str):
    value = ds.attrs.get(name)
    return None if value is None else np.asarray(value).reshape(()).item()
