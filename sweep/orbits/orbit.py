"""Periodic orbits as objects: ``sweep.find_orbit`` (numerics §13).

Newton (``newton``) on F(z) = Φⁿ(z) − z at drive phase 0, Φⁿ the HHT map over n
periods (``period_map``), from a settled run of the point (the sweep's own kernel, its
transient and steady test) or from a given state. The Dataset holds the orbit's state, its
residual, period, multipliers (by decreasing modulus, the free slider's neutral pair set
apart), whether it is stable, its tip amplitude and impacts, and its time series over the n
periods. An unconverged Newton says so in ``orbit_status`` and its orbit variables are NaN.
"""

from __future__ import annotations

import logging
import math
from typing import NamedTuple

import numpy as np
import xarray as xr

from kernels import COLUMN, PARAM, Numerics, status, steps_per_period
from sweep import params
from sweep.engine import compute_points, on_disk, warm_sweep_kernels
from sweep.periodic import (
    ORBIT_ALPHA,
    Problem,
    Solution,
    correct,
    excursion,
    leading,
    multipliers,
    repeats,
    stiff_steps,
)
from sweep.single_run import node_coordinate, read_start
from sweep.spec import SweepNumerics, check_numerics, make_spec, numerics_given
from sweep.store import provenance
from sweep.variables import CORE, FORCE, ORBIT_COORDINATES, ORBIT_STATE, ORBIT_VARIABLES, declared

# |μ| up to 1 + this is stable: a heavy slider's slow pair sits within 4e-6 of the circle
STABILITY_MARGIN = 1e-6
# the longest orbit Newton is asked for, and the most steps a drive period may take: a run
# of Φⁿ keeps every step's samples (12 numbers) and 3M + 4 tangent vectors
MAX_PERIOD = 64
MAX_STEPS_PER_PERIOD = 100_000
# Newton stalled below this residual: the map is not smooth there; a finer step is tried
STALL, RETRIES = 1e-5, 2
# a run that did not settle is continued this many drive periods (at most this many steps)
# and Newton starts on each period's closest return, if within RETURN_MAX (``close_returns``)
RETURN_PERIODS, RETURN_STEPS, RETURN_MAX = 400, 1_000_000, 0.1


class Setting(NamedTuple):
    """A checked orbit problem: the model row, the numerics, the steps per period, and
    where Newton started (``first_orbit``; the orbit file's ``newton_start``)."""

    row: np.ndarray
    model: dict
    numerics: SweepNumerics
    discretisation: Numerics
    steps: int
    start: str = "the given state"


def setting(values: dict, numerics: dict | None, omegas=None, axis_values=None) -> Setting:
    """Check the model parameters (``values`` over the defaults) and the numerics (the
    sweep's, ``spec.numerics``), with a step count per period that holds Δt ≤ dt and the
    contact's resolution wherever λ goes (``axis_values``: (axis, values) of a branch)."""
    if not isinstance(values, dict):
        raise ValueError(f"params must be a mapping of model parameter names, got {values!r}")
    model = params.validate_model({**params.MODEL_DEFAULTS, **values})
    nm = check_numerics({**numerics_given(numerics), "lyapunov_count": 0})
    if nm.scheme != "monolithic":
        raise ValueError(
            "orbits need scheme = 'monolithic' (Newton uses the tangent map of numerics §9; "
            f"the staggered scheme has none), got scheme = {nm.scheme!r}"
        )
    row = np.array([model[name] for name in PARAM._fields], dtype=float)
    rows = [row]
    if axis_values is not None:
        axis, lams = axis_values
        for lam in lams:
            other = row.copy()
            other[getattr(PARAM, axis)] = lam
            rows.append(other)
    steps = max(
        int(
            steps_per_period(
                r[PARAM.omega],
                nm.dt,
                nm.samples_per_period,
                r[PARAM.kappa],
                r[PARAM.m],
                nm.M,
                nm.max_contact_resolution,
            )
        )
        for r in rows
    )
    steps = max(steps, max(stiff_steps(r, nm.M, nm.samples_per_period) for r in rows))
    if steps > MAX_STEPS_PER_PERIOD:
        slowest = min(r[PARAM.omega] for r in rows)
        raise ValueError(
            f"an orbit at omega = {slowest!r} with dt = {nm.dt!r} takes {steps} steps a drive "
            f"period; at most {MAX_STEPS_PER_PERIOD} are allowed (each run of the orbit's map "
            "keeps every step): raise dt or omega, or lower max_contact_resolution's demand"
        )
    disc = Numerics(
        nm.M,
        2 * math.pi / row[PARAM.omega] / steps,
        nm.alpha,
        params.SCHEMES[nm.scheme],
        params.FORCINGS[nm.forcing],
    )
    return Setting(row, model, nm, disc, steps)


def settled(s: Setting) -> tuple[np.ndarray, int]:
    """The state and period of the point's settled run: the sweep's kernel with its
    transient and steady test (``sweep.engine.compute``), ending at drive phase 0."""
    grid = {name: [s.model[name]] for name in params.AXES}
    fixed = {k: v for k, v in s.model.items() if k not in grid}
    keep = (
        "dt",
        "M",
        "alpha",
        "forcing",
        "samples_per_period",
        "max_contact_resolution",
        "transient_periods",
        "max_transient_periods",
        "record_periods",
        "period_max",
        "period_tol",
        "steady_tol",
    )
    given = {k: getattr(s.numerics, k) for k in keep}
    spec = make_spec(grid, fixed, given | {"lyapunov_count": 0})
    count = settling_count(spec.rail)
    if count:
        spec = make_spec(grid, fixed, given | {"lyapunov_count": count})
    out = compute_points(spec, spec.points(0, 1))
    z = np.concatenate([np.ravel(out[name][0]) for name in (*CORE, FORCE)])
    return z, int(out["period"][0])


def settling_count(rail: bool) -> int:
    """The settling run's ``lyapunov_count``: the sweep's kernel in the version already on
    disk, with a tangent lane or without (its state and period are the same bit for bit),
    so that after a sweep the first orbit compiles only the orbit's own kernel; with
    neither, the version without, compiled first on two cores and announced."""
    if on_disk(False, rail):
        return 0
    if on_disk(True, rail):
        return 1
    warm_sweep_kernels(False, rail, logging.WARNING)
    return 0


def start_state(s: Setting, initial_state) -> np.ndarray:
    """z from a run's or a sweep point's final state (``sweep.single_run.state``), at drive phase
    0."""
    run = {"omega": s.model["omega"], "E": s.model["E"], "dt": math.nan, "forcing": "consistent"}
    st = read_start(initial_state, s.numerics.M, run)
    return np.concatenate((st.u, st.v, st.a, [st.x, st.xd, st.xa, st.fc]))


def solve(s: Setting, z0, period: int | None, period_max: int) -> tuple:
    """(n, orbit, setting): Newton at the point from ``z0`` (or {n: start},
    ``close_returns``) on the n-period map (``period`` None: n = 1, 2, … up to
    ``period_max`` until one converges). Where Newton stalls on a
    small residual (below ``STALL``, not a divergence), the map is not smooth near the orbit
    (a graze; damped stops or friction, where the tangent is the flow's: numerics §13); the
    orbit is sought again at the next finer step count, up to ``RETRIES`` times, and the
    setting it was found with returned."""
    for _ in range(RETRIES + 1):
        n, sol = _solve_at(s, z0, period, period_max)
        if sol.converged or not sol.residual < STALL:
            return n, sol, s
        steps = s.steps + s.numerics.samples_per_period
        omega = s.row[PARAM.omega]
        s = s._replace(
            steps=steps, discretisation=s.discretisation._replace(dt=2 * math.pi / omega / steps)
        )
    return n, sol, s


def _solve_at(s: Setting, z0, period: int | None, period_max: int) -> tuple:
    tried = [period] if period is not None else range(1, period_max + 1)
    # one start for every period, or one per period (``close_returns``): only those
    starts = z0 if isinstance(z0, dict) else dict.fromkeys(tried, z0)
    best = None
    for n in (n for n in tried if n in starts):
        sol = correct(Problem(s.row, None, s.discretisation, s.steps, n), starts[n])
        if best is None or sol.converged or sol.residual < best[1].residual:
            best = (n, sol)
        if sol.converged:
            break
    n, sol = best
    if sol.converged and period is None:  # a period-1 orbit is a fixed point of Φ³ too
        for d in (d for d in range(1, n) if n % d == 0):
            problem = Problem(s.row, None, s.discretisation, s.steps, d)
            if repeats(problem, sol.z):
                shorter = correct(problem, sol.z)
                # a d-orbit that is unstable where the n-orbit is not is another orbit:
                # the n-orbit split by less than REPEAT_TOL (numerics §12's true period)
                if shorter.converged and _lead(shorter, s) <= _lead(sol, s) + 1e-3:
                    return d, shorter
    return n, sol


def _lead(sol: Solution, s: Setting) -> float:
    """|μ| of the leading multiplier but the neutral ones, per drive period."""
    mu, neutral = multipliers(sol.evaluation.jacobian, s.numerics.M, sol.evaluation.coupled)
    periods = sol.evaluation.samples.shape[0] / s.steps
    return leading(mu, neutral) ** (1.0 / periods)


def check_period(period) -> int | None:
    if period is None:
        return None
    if (
        isinstance(period, bool)
        or not isinstance(period, (int, np.integer))
        or not 1 <= period <= MAX_PERIOD
    ):
        raise ValueError(
            f"period must be None (found) or an integer from 1 to {MAX_PERIOD}, got {period!r}"
        )
    return int(period)


def find_orbit(
    params: dict,
    period: int | None = None,
    initial_state: xr.Dataset | None = None,
    numerics: dict | None = None,
) -> xr.Dataset:
    """The periodic orbit of the point ``params`` (model parameters over the defaults):
    Newton on Φⁿ(z) − z at drive phase 0 from ``initial_state`` (a run's or a sweep point's
    final state, ``sweep.single_run.state``) or, by default, from the point's settled run, whose
    period
    is n unless ``period`` is given (a settled run without a period: n = 1 … period_max, the
    first that converges). ``numerics``: the sweep's (``dt``, ``M``, ``transient_periods``,
    …; ``scheme`` monolithic). Returns a Dataset: ``orbit_status`` (converged or not),
    ``newton_residual`` (relative, ≤ 1e-10 when converged), ``newton_iterations``,
    ``period``, the multipliers ``floquet_modulus(multiplier)`` and ``floquet_argument`` by
    decreasing modulus, ``neutral_multipliers`` (2 for an orbit without impacts: the free
    slider's family, listed first, not counted in ``stable``), ``stable``,
    ``tip_amplitude``, ``impacts_per_period``, ``stop_excursion`` (the gap's excursion
    beyond the nearer stop: > 0 impacting, < 0 clear of both), the state ``orbit_u(node)``,
    …, and the time series ``tip``, ``slider``, … over the n periods (``orbit_time``)."""
    n, sol, s = first_orbit(setting(params, numerics), period, initial_state)
    return orbit_dataset(s, n, sol)


def first_orbit(s: Setting, period, initial_state) -> tuple:
    """(n, orbit, setting) of ``find_orbit`` and of a branch's first point: Newton from
    ``initial_state`` or the point's settled run, on ``period`` or the one found. A run
    that did not settle (no period: chaotic, quasi-periodic or a slow transient) is carried
    on, and Newton starts on each period's closest return (``close_returns``)."""
    n = check_period(period)
    if initial_state is not None:
        z0 = start_state(s, initial_state)
        s = s._replace(start="initial_state")
    else:
        z0, found = settled(s)
        s = s._replace(start=f"the settled run's final state (period {found})")
        if found < 1:
            wanted = [n] if n is not None else range(1, s.numerics.period_max + 1)
            z0, returns = close_returns(s, z0, wanted)
            said = "; ".join(
                f"period {m} within {r:.2g} (relative) after {k} periods"
                for m, (k, r) in returns.items()
            )
            s = s._replace(
                start=f"the closest return of the settled run (not settled), continued: {said}"
                if returns
                else "the settled run's final state (not settled; its continued run failed)"
            )
        n = n if n is not None else (found if found >= 1 else None)
    return solve(s, z0, n, s.numerics.period_max)


def close_returns(s: Setting, z0: np.ndarray, periods) -> tuple[dict, dict]:
    """({n: z}, {n: (k, return)}) for each period n whose closest return over a continued
    run from ``z0`` (RETURN_PERIODS drive periods, fewer where a period takes many steps: at
    most RETURN_STEPS) is within RETURN_MAX (relative, in u, v, x, ẋ): the strobe z_k with the
    least |z_{k+n} − z_k|, where an orbit of period n embedded in the motion passes
    close (a chaotic run's unstable orbits; numerics §13); none within: the closest one
    alone. Runs without tangents only."""
    one = Problem(s.row, None, s.discretisation, s.steps, 1)
    phi = one.phi()
    count = max(2 * max(periods), min(RETURN_PERIODS, RETURN_STEPS // s.steps))
    strobes = [np.asarray(z0, dtype=float)]
    for _ in range(count):
        ev = phi(strobes[-1], jacobian_too=False)
        if ev.code in status.FATAL or not np.all(np.isfinite(ev.end)):
            break
        strobes.append(ev.end)
    zs = np.array(strobes)
    w = one.weights * one.mask[: one.weights.size]
    scaled = zs * w
    sizes = np.maximum(np.linalg.norm(scaled, axis=1), 1e-300)
    best = {}
    for n in periods:
        if zs.shape[0] > n:
            returns = np.linalg.norm(scaled[n:] - scaled[:-n], axis=1) / sizes[:-n]
            k = int(np.argmin(returns))
            best[n] = (float(returns[k]), zs[k], k)
    if not best:  # the run failed at once: Newton from where it started, for its verdict
        return {n: zs[0] for n in periods}, {}
    starts = {n: z for n, (r, z, _) in best.items() if r <= RETURN_MAX}
    if not starts:  # none came back close: the closest one only (Newton will say)
        n = min(best, key=lambda n: best[n][0])
        starts = {n: best[n][1]}
    return starts, {n: (best[n][2], best[n][0]) for n in starts}


def orbit_dataset(s: Setting, n: int, sol: Solution, spectrum: tuple | None = None) -> xr.Dataset:
    """One orbit as a Dataset (``find_orbit``); ``spectrum``: its (μ, neutral) if known
    (a branch's point has them)."""
    M = s.numerics.M
    ev = sol.evaluation
    ok = sol.converged
    code = 0 if ok else (2 if not math.isfinite(sol.residual) else 1)
    if not ok:
        mu, neutral = np.full(3 * M + 4, np.nan + 0j), 0
    else:
        mu, neutral = spectrum if spectrum is not None else multipliers(ev.jacobian, M, ev.coupled)
    ds = xr.Dataset(attrs={**provenance(), "title": "periodic orbit (sweep.find_orbit)"})
    v = ORBIT_VARIABLES
    ds["orbit_status"] = declared(v["orbit_status"], code)
    ds["newton_residual"] = declared(v["newton_residual"], sol.residual)
    ds["newton_iterations"] = declared(v["newton_iterations"], sol.iterations)
    ds["period"] = declared(v["period"], n)
    ds["status"] = declared(v["status"], ev.code)
    for name, value in orbit_values(s, sol, mu, neutral).items():
        ds[name] = value if ok else value.where(False)
    ds["node"] = node_coordinate(M)
    for name, part in zip(ORBIT_STATE, _state_parts(sol.z, M), strict=True):
        ds[name] = declared(v[name], part if ok else np.full(np.shape(part), np.nan))
    if ok:
        ds.update(time_series(s, n, sol))
    ds.attrs.update({k: float(v) for k, v in s.model.items()})
    ds.attrs.update(
        time_step=s.discretisation.dt,
        steps_per_period=s.steps,
        M=M,
        alpha=ORBIT_ALPHA,  # the orbit map's member of the HHT family (numerics §13)
        newton_tol=1e-10,
        newton_start=s.start,
    )
    return ds


def orbit_values(s: Setting, sol: Solution, mu: np.ndarray, neutral: int) -> dict:
    """The orbit's summaries as DataArrays: multipliers, stability, amplitude, impacts."""
    ev, M = sol.evaluation, s.numerics.M
    tip = ev.samples[:, COLUMN.tip] if ev.samples is not None else np.array([np.nan])
    periods = ev.samples.shape[0] / s.steps if ev.samples is not None else 1.0
    lead = leading(mu, neutral)
    values = {
        "floquet_modulus": np.abs(mu),
        "floquet_argument": np.angle(mu),
        "neutral_multipliers": neutral,
        # a run that ended in any status but ok (a deep penetration, …) is not called stable
        "stable": int(lead <= 1 + STABILITY_MARGIN and ev.code == status.OK),
        "tip_amplitude": 0.5 * (tip.max() - tip.min()),
        "impacts_per_period": ev.impacts / periods,
        "stop_excursion": excursion(ev.samples, sol.z, M, s.model["g1"], s.model["g2"]),
    }
    return {name: declared(ORBIT_VARIABLES[name], value) for name, value in values.items()}


def time_series(s: Setting, n: int, sol: Solution) -> dict:
    """The orbit over its n periods at the numerics' samples per period, from phase 0."""
    every = s.steps // s.numerics.samples_per_period
    rows = sol.evaluation.samples[every - 1 :: every]
    z, M = sol.z, s.numerics.M
    first = np.zeros(rows.shape[1])
    first[
        [
            COLUMN.tip,
            COLUMN.tip_velocity,
            COLUMN.slider,
            COLUMN.slider_velocity,
            COLUMN.contact_force,
        ]
    ] = z[0], z[M], z[3 * M], z[3 * M + 1], z[3 * M + 3]
    rows = np.vstack((first, rows))
    t = np.arange(rows.shape[0]) * every * s.discretisation.dt
    out = {"orbit_time": declared(ORBIT_COORDINATES["orbit_time"], t)}
    for name in ("tip", "tip_velocity", "slider", "slider_velocity", "contact_force"):
        out[name] = declared(ORBIT_VARIABLES[name], rows[:, getattr(COLUMN, name)])
    return out


def _state_parts(z: np.ndarray, M: int) -> list:
    return [z[:M], z[M : 2 * M], z[2 * M : 3 * M], *(float(v) for v in z[3 * M :])]
