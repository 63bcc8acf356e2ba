"""``sweep.find_orbits``: every settled periodic point of a sweep file Newton-corrected onto
its orbit (numerics §13), with all its multipliers: a file on the sweep's own grid.

Each point found periodic (period n ≥ 1, steady, status ok) starts Newton from its final
state, at its own step (``time_step``) and period; a point on an n-period orbit that repeats
after a divisor of n is given that period (``find_orbit``'s rule), one whose n-period orbit
is unstable is tried on 2n periods as ``floquet = true`` does (``sweep.periodic.floquet``). The
others
are ``not_periodic``. The file holds, per point, ``orbit_status``, ``newton_residual``,
``period``, ``floquet_modulus(…, multiplier)``, ``floquet_argument``, ``stable`` and
``neutral_multipliers``.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import xarray as xr

from kernels import PARAM, Numerics, status
from sweep import params
from sweep.orbits.orbit import STABILITY_MARGIN, Setting, solve
from sweep.periodic import (
    NEUTRAL_MARGIN,
    Problem,
    correct,
    leading,
    multipliers,
    stiff_steps,
)
from sweep.store import check_writable, open_sweep, provenance, write_netcdf
from sweep.variables import (
    CORE,
    FORCE,
    MAP_COORDINATES,
    SWEEP_ORBIT_VARIABLES,
    declared,
    declared_attributes,
)


def check_workers(workers) -> int:
    """The threads of ``find_orbits`` and ``continue_orbits``: None (the CPUs) or ≥ 1."""
    if workers is None:
        return os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be None (the CPUs) or an integer >= 1, got {workers!r}")
    return workers


def in_threads(function, items: list, workers: int) -> list:
    """``function`` of each item, in order, on ``workers`` threads: the kernels (``nogil``)
    and LAPACK release the GIL, so orbits run side by side."""
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(function, items))


def find_orbits(
    store: str | Path, out: str | Path | None = None, workers: int | None = None
) -> xr.Dataset:
    """The orbits of every settled periodic point of the sweep file ``store`` (module
    docstring); written to ``out`` if given. About one tangent run of its n periods a
    point, on ``workers`` threads (default: the CPUs; the
    kernels and LAPACK release the GIL)."""
    workers = check_workers(workers)
    target = check_writable(out, "out") if out is not None else None
    ds, spec = open_sweep(store)
    with ds:
        grid = ds[[*CORE, FORCE, "period", "status", "steady", "time_step"]].load()
    dims, shape = spec.dims, spec.shape
    M, D = spec.numerics.M, 3 * spec.numerics.M + 4
    codes = np.full(shape, 3, dtype=np.int8)
    residual, periods = np.full(shape, np.nan), np.zeros(shape, dtype=np.int64)
    modulus, argument = np.full((*shape, D), np.nan), np.full((*shape, D), np.nan)
    stable, neutral = np.zeros(shape, dtype=np.int8), np.zeros(shape, dtype=np.int8)
    steps = np.full(shape, np.nan)
    jobs = _periodic_points(spec, grid)
    found = in_threads(lambda job: _orbit(*job[1:]), jobs, workers)
    for (index, *_), (n, sol, dt) in zip(jobs, found, strict=True):
        codes[index] = 0 if sol.converged else (2 if not math.isfinite(sol.residual) else 1)
        residual[index], periods[index], steps[index] = sol.residual, n, dt
        if sol.converged:
            mu, neutral[index] = _spectrum(sol, M)
            modulus[index], argument[index] = np.abs(mu), np.angle(mu)
            stable[index] = (
                leading(mu, neutral[index]) <= 1 + STABILITY_MARGIN
                and sol.evaluation.code == status.OK
            )
    result = _dataset(spec, dims, codes, residual, periods, modulus, argument, stable, neutral)
    result["time_step"] = declared(SWEEP_ORBIT_VARIABLES["time_step"], steps, dims)
    result.attrs.update(source_sweep=str(store), sweep_spec=spec.to_json())
    if target is not None:
        write_netcdf(result, target)
    return result


def _periodic_points(spec, grid: xr.Dataset) -> list:
    """(index, row, numerics, Δt, period, z) of each settled periodic point, in grid order."""
    rows = spec.points(0, spec.n_points)
    jobs = []
    for flat in range(spec.n_points):
        where = {d: int(i[0]) for d, i in spec.indices(np.array([flat])).items()}
        point = grid.isel(where)
        period = int(point["period"])
        if period < 1 or int(point["status"]) in status.FATAL or int(point["steady"]) != 1:
            continue
        z = np.concatenate([np.ravel(point[name].values) for name in (*CORE, FORCE)])
        index = tuple(where[d] for d in spec.dims)
        jobs.append((index, rows[flat], spec.numerics, float(point["time_step"]), period, z))
    return jobs


def _orbit(row, nm: dict, dt: float, period: int, z: np.ndarray):
    """(n, solution, Δt): the point's n-period orbit (``orbit.solve``: at the point's step,
    or finer where Newton stalls), or its 2n-period one where
    that one is the stable orbit the point settled on (``floquet.true_period_orbit``'s
    rule)."""
    omega = row[PARAM.omega]
    # the point's step, or finer where the orbit's map needs it (numerics §13, stiff_steps)
    steps = max(round(2 * math.pi / omega / dt), stiff_steps(row, nm.M, 1))
    disc = Numerics(
        nm.M,
        2 * math.pi / omega / steps,
        nm.alpha,
        params.SCHEMES[nm.scheme],
        params.FORCINGS[nm.forcing],
    )
    s = Setting(row, dict(zip(PARAM._fields, row, strict=True)), nm, disc, steps)
    n, sol, s = solve(s, z, period, period)
    if sol.converged and 2 * period <= nm.period_max:
        if leading(*_spectrum(sol, nm.M)) > 1 + NEUTRAL_MARGIN:
            double = correct(Problem(row, None, s.discretisation, s.steps, 2 * period), z)
            if double.converged and leading(*_spectrum(double, nm.M)) <= 1 + NEUTRAL_MARGIN:
                return 2 * period, double, s.discretisation.dt
    return period, sol, s.discretisation.dt


def _spectrum(sol, M: int) -> tuple:
    return multipliers(sol.evaluation.jacobian, M, sol.evaluation.coupled)


def _dataset(spec, dims, codes, residual, periods, modulus, argument, stable, neutral):
    coords = {name: spec.axes[name] for name in spec.axes}
    if spec.continuation:
        coords["direction"] = list(spec.directions)
    ds = xr.Dataset(
        coords=coords,
        attrs={**provenance(), "title": "orbits of a sweep's periodic points (sweep.find_orbits)"},
    )
    for name in coords:  # the sweep's grid, as its maps declare it
        ds[name].attrs.update(declared_attributes(MAP_COORDINATES[name]))
    values = {
        "orbit_status": codes,
        "newton_residual": residual,
        "period": periods,
        "floquet_modulus": modulus,
        "floquet_argument": argument,
        "stable": stable,
        "neutral_multipliers": neutral,
    }
    for name, value in values.items():
        v = SWEEP_ORBIT_VARIABLES[name]
        ds[name] = declared(v, value, (*dims, *v.dims))
    return ds
